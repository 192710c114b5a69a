"""``circa-verify margin`` benchmark (issue 14, item 1): wall time and
verifications per plan and engine, on the shipped models and the alarms
family at deadline ``D* + 1``.

Prints a Markdown table: plan, engine, verdict, parameters, how many have a
critical value (and by which method), verifications, seconds, and the
tightest critical value (parameter, value -> critical). A script, not a
test: it prints wall-clock figures, which tests never assert on.

    python benchmarks/bench_margin.py [--engines latency,zone] [--alarms 2,3,4] [--no-models] [PLAN.yaml ...]
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from circa_verify import api  # noqa: E402
from circa_verify.language.families import alarms_latency_threshold, load_member  # noqa: E402
from circa_verify.language.times import format_time  # noqa: E402
from circa_verify.margins.parameters import parameter_label  # noqa: E402


def row(name: str, plan, engine: str) -> str:
    started = time.perf_counter()
    report = api.margins(plan, engine)
    seconds = time.perf_counter() - started
    found = [m for m in report.margins if m.critical is not None]
    methods = ", ".join(f"{sum(m.method == k for m in found)} {k}" for k in ("structure", "search")
                        if any(m.method == k for m in found))
    tightest = min(found, key=lambda m: m.margin) if found else None
    tight = "-" if tightest is None else (f"{parameter_label(tightest.kind, tightest.name)}: "
                                          f"{format_time(tightest.value)} -> {format_time(tightest.critical)}")
    return (f"| {name} | {engine} | {report.verdict} | {len(report.margins)} | {len(found)}"
            f"{f' ({methods})' if methods else ''} | {report.stats['verifications']} | {seconds:.2f} | {tight} |")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("plans", nargs="*")
    parser.add_argument("--engines", default="latency,zone")
    parser.add_argument("--alarms", default="2,3,4", help="alarms sizes (empty: none)")
    parser.add_argument("--no-models", action="store_true", help="leave out models/*.yaml")
    args = parser.parse_args()
    engines = [e for e in args.engines.split(",") if e]
    plans = [(p, api.load_plan(p)) for p in args.plans]
    if not args.plans and not args.no_models:
        plans += [(str(p.relative_to(ROOT)), api.load_plan(str(p))) for p in sorted((ROOT / "models").glob("*.yaml"))]
    for n in [int(k) for k in args.alarms.split(",") if k]:
        deadline = alarms_latency_threshold(n) + 1
        plans.append((f"alarms n={n}, deadline D*+1 = {deadline} s", load_member("alarms", n, deadline)))
    print(f"Python {platform.python_version()}, {time.strftime('%Y-%m-%d')}")
    print()
    print("| plan | engine | verdict | parameters | critical found (method) | verifications | seconds | tightest |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, plan in plans:
        for engine in engines:
            print(row(name, plan, engine), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
