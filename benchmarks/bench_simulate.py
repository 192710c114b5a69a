"""Simulation benchmark: 10,000 runs per case, against the exact engine's verdict.

Prints a table: case, exact verdict, whether the zone engine's
counterexample replays to FAILURE in the simulated world, runs, failures,
first failing run, seconds, runs per second, and a check: a failure seen for a plan the exact
engine verifies is a MISMATCH (a bug somewhere: the simulator only shows
runs SEMANTICS.md allows); ``ghost`` and ``fig2`` must show their failure
(MISSED otherwise); a counterexample that does not replay is NO REPLAY.
Exits 1 on any of these.

    python benchmarks/bench_simulate.py [--runs 10000] [--seed 1] [--models] [CASE.yaml ...]

Cases default to the plans with a simulator column in the tests' table
(``tests/cases/expected.yaml``); with
``--models`` the shipped models are added. A script, not a test: it prints
wall-clock figures, which tests never assert on.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from circa_verify.language.errors import InputError  # noqa: E402
from circa_verify.language.plan import load_plan  # noqa: E402
from circa_verify.simulator.engine import simulate  # noqa: E402
from circa_verify.simulator.replay import replay_trace  # noqa: E402
from circa_verify.language.times import format_time  # noqa: E402

MUST_FAIL = {"ghost", "fig2"}


def exact_verdict(plan) -> tuple[str, str]:
    """The zone engine's verdict, and whether its counterexample replays to
    FAILURE in the simulated world (through the JSON the CLI writes)."""
    try:
        from circa_verify.zones.engine import verify_zone
    except ImportError:
        return "?", "-"
    verdict = verify_zone(plan)
    if verdict.verified:
        return "verified", "-"
    replayed = replay_trace(plan, verdict.trace)
    return "violation", "yes" if replayed.failed else "NO"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", help="plan files (default: the simulator's cases of tests/cases)")
    parser.add_argument("--runs", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--models", action="store_true", help="add the shipped models/*.yaml")
    args = parser.parse_args(argv)
    cases = ROOT / "tests" / "cases"
    table = yaml.safe_load((cases / "expected.yaml").read_text(encoding="utf-8"))
    paths = [Path(p) for p in args.cases] or [cases / name for name in sorted(table) if "simulator" in table[name]]
    if args.models:
        paths += sorted((ROOT / "models").glob("*.yaml"))
    header = ("case", "exact", "replay", "runs", "failures", "first", "sim. time", "seconds", "runs/s", "check")
    rows = [header]
    bad = 0
    total_runs = 0
    total_seconds = 0.0
    for path in paths:
        try:
            plan = load_plan(str(path))
        except InputError:
            rows.append((path.stem, "bad input", "-", "-", "-", "-", "-", "-", "-", "skipped"))
            continue
        if plan.rules is None:
            continue
        exact, replayed = exact_verdict(plan)
        started = time.perf_counter()
        report = simulate(plan, runs=args.runs, seed=args.seed, keep_traces=1)
        seconds = time.perf_counter() - started
        total_runs += report.runs
        total_seconds += seconds
        check = "ok"
        if report.failures and exact == "verified":
            check = "MISMATCH"
        elif path.stem in MUST_FAIL and not report.failures:
            check = "MISSED"
        elif replayed == "NO":
            check = "NO REPLAY"
        bad += check != "ok"
        rows.append((path.stem, exact, replayed, str(report.runs), str(report.failures),
                     str(report.failing_runs[0]) if report.failures else "-",
                     format_time(report.simulated_time), f"{seconds:.2f}", f"{report.runs / seconds:,.0f}", check))
    widths = [max(len(row[c]) for row in rows) for c in range(len(header))]
    for k, row in enumerate(rows):
        print("  ".join(cell.ljust(widths[c]) if c in (0, 1, 2, 9) else cell.rjust(widths[c]) for c, cell in enumerate(row)))
        if k == 0:
            print("  ".join("-" * w for w in widths))
    if total_seconds:
        print(f"\n{total_runs} runs in {total_seconds:.1f} s: {total_runs / total_seconds:,.0f} runs/s overall")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
