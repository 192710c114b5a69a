"""What the tightest preemption slack costs the latency engine (issue 14, item 2).

For each N, the alarms member at its smallest whole deadline (verified) is
verified without the slack (``verify_latency(slack=False)``), and then the
slack is read off the finest fixpoint (:func:`circa_verify.latency.slack.latency_slack`
on a fixpoint computed outside the timing, as the engine holds it: the
bound sets are cached). That reading is the slack's whole cost when the
finest fixpoint decided, as on this family (the coarse pass does not prove
it); when the coarse pass proves a plan, the finest fixpoint is computed
too. Wall-clock seconds, the machine shared (figures vary by 2x).

    python benchmarks/bench_slack.py [--backend cudd] [N ...]
"""

from __future__ import annotations

import argparse
import time

from circa_verify.language.families import alarms_min_whole_deadline, load_member
from circa_verify.latency.engine import verify_latency
from circa_verify.latency.loop import Loop
from circa_verify.latency.slack import latency_slack
from circa_verify.latency.timed import least_fixpoint


def seconds(plan, backend: str, slack: bool):
    started = time.perf_counter()
    verdict = verify_latency(plan, backend=backend, slack=slack)
    return verdict, time.perf_counter() - started


def reading(plan, backend: str):
    """The slack and the seconds :func:`latency_slack` takes on the finest fixpoint."""
    loop = Loop(plan, backend)
    fix = least_fixpoint(loop)
    started = time.perf_counter()
    slack = latency_slack(loop, fix)
    return slack, time.perf_counter() - started


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="cudd")
    parser.add_argument("sizes", nargs="*", type=int, default=[13, 24])
    args = parser.parse_args(argv)
    print(f"backend: {args.backend}")
    print("| N | deadline | verified without slack: s | slack reading: s | share | slack |")
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        deadline = alarms_min_whole_deadline(n)
        plan = load_member("alarms", n, deadline)
        without, plain = seconds(plan, args.backend, False)
        slack, cost = reading(plan, args.backend)
        assert without.verified and without.stats.get("reachable_states") is not None and slack is not None
        print(f"| {n} | {deadline} s | {plain:.2f} | {cost:.3f} | {cost / plain:.1%} | {slack.value} s "
              f"({slack.transition}: L_min {slack.lmin} s, D_max {slack.dmax} s) |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
