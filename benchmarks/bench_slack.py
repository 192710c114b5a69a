"""What the tightest preemption slack costs the latency engine (issue 14, item 2).

For each N, the alarms member at its smallest whole deadline (verified) is
verified with and without the slack (``verify_latency(slack=...)``); the
difference is the slack's cost: reading the L_min and D_max classes of the
fixpoint, plus the finest fixpoint itself when the coarse pass proved the
plan. The plan is built outside the timing; wall-clock seconds.

    python benchmarks/bench_slack.py [--backend cudd] [N ...]
"""

from __future__ import annotations

import argparse
import time

from circa_verify.language.families import alarms_min_whole_deadline, load_member
from circa_verify.latency.engine import verify_latency


def seconds(plan, backend: str, slack: bool):
    started = time.perf_counter()
    verdict = verify_latency(plan, backend=backend, slack=slack)
    return verdict, time.perf_counter() - started


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="cudd")
    parser.add_argument("sizes", nargs="*", type=int, default=[13, 24])
    args = parser.parse_args(argv)
    print(f"backend: {args.backend}")
    print("| N | deadline | coarse pass proved it | seconds without slack | seconds with slack | overhead | slack |")
    print("|---|---|---|---|---|---|---|")
    for n in args.sizes:
        deadline = alarms_min_whole_deadline(n)
        plan = load_member("alarms", n, deadline)
        seconds(plan, args.backend, False)   # warm the caches of the process (imports, BDD package)
        without, plain = seconds(plan, args.backend, False)
        verdict, timed = seconds(plan, args.backend, True)
        assert verdict.verified and without.verified and verdict.slack is not None
        coarse = verdict.stats.get("reachable_states") is None
        print(f"| {n} | {deadline} s | {'yes' if coarse else 'no'} | {plain:.2f} | {timed:.2f} | "
              f"{timed - plain:+.2f} s ({(timed - plain) / plain:+.0%}) | {verdict.slack.value} s "
              f"({verdict.slack.transition}) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
