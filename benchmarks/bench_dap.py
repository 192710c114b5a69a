"""Dynamic Abstraction Planning against the classic CIRCA planner (issue 7).

For growing members of a family (``circa_verify.language.families``), runs
``synthesize(domain)`` (DAP, with its portfolio) and
``synthesize(domain, abstraction=False)`` (the classic planner over concrete
states), each with a time limit, and prints one markdown row per size:
plan-graph nodes created (re-creations after backtracking included), plan
nodes, splits, backtracks and planning seconds of each, the ratios, and
whether the latency engine verifies the DAP plan (its seconds apart: the
verifier is the same for both). Then DAP alone on larger members until it
needs more than the limit: the largest size DAP plans in time.

    python benchmarks/bench_dap.py [--family puma|alarms] [--limit 60] [SIZE ...]
    python benchmarks/bench_dap.py --models      # the shipped models/*.circa
    python benchmarks/bench_dap.py --symbolic [--family alarms] [SIZE ...]
    python benchmarks/bench_dap.py --symbolic --family puma --alternate 3 8 4096

``--symbolic`` (issue 15): the portfolio with its symbolic phase, the
portfolio without it (as before issue 15) and the classic planner, side by
side on each size; a planner that ran out of the limit is not run on larger
sizes.
"""

from __future__ import annotations

import argparse
import time

from circa_verify.language import families
from circa_verify.synthesis.planner import synthesize
from circa_verify.language.grammar import load_domain, parse_domain
from circa_verify.latency.engine import verify_latency

DEFAULT_SIZES = {
    "puma": [2, 4, 6, 8, 12, 16, 24, 32],
    "alarms": [1, 2, 3, 4, 5, 6, 7],
}
BEYOND = {
    "puma": [64, 256, 1024, 4096, 16384, 65536],
    "alarms": [8, 9, 10],
}


def member(family: str, size: int):
    if family == "puma":
        text, _ = families.puma_domain_only(size)
    else:
        text, _ = families.alarms_domain_only(size, families.alarms_min_whole_deadline(size))
    return parse_domain(text, f"{family}-{size}.circa")


def plan(domain, abstraction: bool, limit: float, symbolic: bool = True):
    started = time.perf_counter()
    result = synthesize(domain, abstraction=abstraction, verify=False, seconds=limit, symbolic=symbolic)
    return result, time.perf_counter() - started


def cell(result, wall: float, limit: float) -> list[str]:
    s = result.stats
    if result.found:
        found = "yes"
    elif wall >= limit:
        found = "timeout"
    else:
        found = "budget" if result.why is not None and not result.why.proved else "no plan"
    return [found, str(s.nodes_created), str(s.plan_nodes if result.found else "-"), str(s.splits),
            str(s.backtracks), f"{s.seconds:.3f}"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int)
    parser.add_argument("--family", choices=sorted(DEFAULT_SIZES), default="puma")
    parser.add_argument("--limit", type=float, default=60.0, help="seconds per planner run")
    parser.add_argument("--no-beyond", action="store_true", help="skip the DAP-only larger sizes")
    parser.add_argument("--beyond-only", action="store_true", help="only the DAP-only larger sizes")
    parser.add_argument("--models", action="store_true", help="the shipped models instead of a family")
    parser.add_argument("--symbolic", action="store_true",
                        help="with and without the symbolic phase, and the classic planner (issue 15)")
    parser.add_argument("--alternate", type=int, default=0, metavar="R",
                        help="with --symbolic: the portfolio without and with the symbolic phase, alternating, "
                             "R times each per size (one line per run)")
    args = parser.parse_args(argv)
    if args.models:
        return models(args.limit)
    if args.symbolic and args.alternate:
        return alternate(args.family, args.sizes or SYMBOLIC_SIZES[args.family], args.limit, args.alternate)
    if args.symbolic:
        return symbolic_table(args.family, args.sizes or SYMBOLIC_SIZES[args.family], args.limit)
    sizes = args.sizes or DEFAULT_SIZES[args.family]
    print(f"family {args.family}, limit {args.limit:g} s per run")
    if args.beyond_only:
        return beyond(args.family, args.limit)
    print()
    print("| size | states | DAP found | DAP nodes created | DAP plan nodes | DAP splits | DAP backtracks "
          "| DAP s | DAP phase | classic found | classic nodes created | classic plan nodes (reachable states) "
          "| classic backtracks | classic s | nodes ratio | time ratio | DAP plan verified (latency, s) |")
    print("|" + "---|" * 17)
    last_classic = None
    for size in sizes:
        domain = member(args.family, size)
        dap, dap_wall = plan(domain, True, args.limit)
        classic, classic_wall = plan(domain, False, args.limit)
        checked = "-"
        if dap.plan is not None:
            started = time.perf_counter()
            verdict = verify_latency(dap.plan)
            checked = f"{'yes' if verdict.verified else 'NO'} ({time.perf_counter() - started:.2f})"
        d, c = cell(dap, dap_wall, args.limit), cell(classic, classic_wall, args.limit)
        ratio_nodes = (f"{classic.stats.nodes_created / max(1, dap.stats.nodes_created):.1f}x"
                       if classic.found and dap.found else "-")
        ratio_time = (f"{classic.stats.seconds / max(1e-9, dap.stats.seconds):.1f}x"
                      if classic.found and dap.found else "-")
        print(f"| {size} | {domain.state_count()} | {d[0]} | {d[1]} | {d[2]} | {d[3]} | {d[4]} | {d[5]} "
              f"| {dap.stats.phase} | {c[0]} | {c[1]} | {c[2]} | {c[4]} | {c[5]} | {ratio_nodes} | {ratio_time} "
              f"| {checked} |", flush=True)
        if classic.found:
            last_classic = (size, dap, classic)
    print()
    if last_classic:
        size, dap, classic = last_classic
        print(f"largest size the classic planner finishes within {args.limit:g} s: {size} "
              f"(classic {classic.stats.nodes_created} nodes created, {classic.stats.seconds:.3f} s; "
              f"DAP {dap.stats.nodes_created} nodes created, {dap.stats.seconds:.3f} s)")
    if args.no_beyond:
        return 0
    return beyond(args.family, args.limit)


SYMBOLIC_SIZES = {
    "puma": [8, 4096],
    "alarms": list(range(4, 14)),
}


def symbolic_table(family: str, sizes: list[int], limit: float) -> int:
    """The portfolio with its symbolic phase against the portfolio without
    it and the classic planner (issue 15); the latency engine re-verifies
    the plan of the first (its seconds apart)."""
    print(f"family {family}, limit {limit:g} s per run")
    print()
    print("| size | states | portfolio found | phase | TAPs | symbolic steps | symbolic s | nodes created | s "
          "| verified (latency, s) | without symbolic: found | phase | TAPs | nodes created | s "
          "| classic found | TAPs | nodes created | s |")
    print("|" + "---|" * 19)
    timed_out: dict[str, int] = {}

    def run(name: str, size: int, domain, abstraction: bool, symbolic: bool) -> list[str]:
        if name in timed_out:
            return [f"not run (timeout at {timed_out[name]})"] + ["-"] * (4 if name == "before" else 3)
        result, wall = plan(domain, abstraction, limit, symbolic)
        found = cell(result, wall, limit)[0]
        if found == "timeout":
            timed_out[name] = size
        s = result.stats
        taps = str(len(result.plan.rules)) if result.plan is not None else "-"
        phase = [s.phase or "-"] if name == "before" else []
        return [found] + phase + [taps, str(s.nodes_created), f"{s.seconds:.3f}"]

    for size in sizes:
        domain = member(family, size)
        result, wall = plan(domain, True, limit, True)
        s = result.stats
        checked = "-"
        if result.plan is not None:
            started = time.perf_counter()
            verdict = verify_latency(result.plan)
            checked = f"{'yes' if verdict.verified else 'NO'} ({time.perf_counter() - started:.2f})"
        now = [cell(result, wall, limit)[0], s.phase or "-",
               str(len(result.plan.rules)) if result.plan is not None else "-", str(s.symbolic_steps),
               f"{s.symbolic_seconds:.3f}", str(s.nodes_created), f"{s.seconds:.3f}", checked]
        before = run("before", size, domain, True, False)
        classic = run("classic", size, domain, False, True)
        print(f"| {size} | {domain.state_count()} | " + " | ".join(now + before + classic) + " |", flush=True)
    return 0


def alternate(family: str, sizes: list[int], limit: float, repeat: int) -> int:
    """The portfolio without and with its symbolic phase, alternating (the
    load of a shared machine then falls on both alike)."""
    print(f"family {family}, limit {limit:g} s per run, {repeat} runs each, alternating")
    for size in sizes:
        domain = member(family, size)
        for _ in range(repeat):
            for symbolic in (False, True):
                result, wall = plan(domain, True, limit, symbolic)
                s = result.stats
                print(f"size {size}: symbolic {'on ' if symbolic else 'off'} found {cell(result, wall, limit)[0]}, "
                      f"phase {s.phase}, {s.nodes_created} nodes created, {s.plan_nodes} plan nodes, "
                      f"{s.symbolic_steps} symbolic steps, {s.seconds:.3f} s", flush=True)
    return 0


def models(limit: float) -> int:
    """Each shipped domain, planned by DAP and by the classic planner."""
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent / "models"
    print("| model | states | planner | found | phase | nodes created | plan nodes | splits | backtracks "
          "| TAPs | s | latency engine verifies (s) |")
    print("|" + "---|" * 12)
    for path in sorted(root.glob("*.circa")):
        domain = load_domain(str(path))
        for abstraction in (True, False):
            result, _ = plan(domain, abstraction, limit)
            s = result.stats
            checked = "-"
            if result.plan is not None:
                started = time.perf_counter()
                verdict = verify_latency(result.plan)
                checked = f"{'yes' if verdict.verified else 'NO'} ({time.perf_counter() - started:.1f})"
            print(f"| {path.stem} | {domain.state_count()} | {'DAP' if abstraction else 'classic'} "
                  f"| {'yes' if result.found else 'no'} | {s.phase or '-'} | {s.nodes_created} | {s.plan_nodes} "
                  f"| {s.splits} | {s.backtracks} | {s.taps} | {s.seconds:.3f} | {checked} |", flush=True)
    return 0


def beyond(family: str, limit: float) -> int:
    """DAP alone on larger members until one takes longer than ``limit``."""
    largest = None
    for size in BEYOND[family]:
        started = time.perf_counter()
        domain = member(family, size)
        dap, wall = plan(domain, True, limit)
        wall = time.perf_counter() - started
        print(f"DAP alone, size {size} ({domain.state_count()} states): found {dap.found}, "
              f"{dap.stats.nodes_created} nodes created, {dap.stats.plan_nodes} plan nodes, "
              f"{dap.stats.seconds:.3f} s planning, {wall:.1f} s with parsing, phase {dap.stats.phase}", flush=True)
        if not dap.found or wall > limit:
            break
        largest = size
    if largest is not None:
        print(f"largest size DAP plans within {limit:g} s, parsing included (of those tried): {largest}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
