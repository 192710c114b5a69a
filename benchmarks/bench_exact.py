"""Engine ``exact`` on the alarms family (issue 13, item 1).

For each N: the member at ``D* + 1`` (verified) and at ``D*`` (a violation),
``D* = (2N - 1)(N + 1)`` s (:func:`circa_verify.language.families.alarms_latency_threshold`),
verified through :func:`circa_verify.verify` with ``engine="exact"``: the
verdict, the route that answered, wall-clock seconds (the plan is built
outside the timing) and the zones the cut search explored.

With ``--random K``: K random small plans (the strategy of
``tests/random_plans.py`` as ``tests/test_exact.py`` draws them), how often
each route answered, and whether ``exact`` equalled ``zone`` on each.

    python benchmarks/bench_exact.py [N ...]
    python benchmarks/bench_exact.py --random 500
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from pathlib import Path

import circa_verify as cv
from circa_verify.language.families import alarms_latency_threshold, load_member


def run(n: int, deadline: int):
    """The verdict and the wall-clock seconds of one exact run."""
    plan = load_member("alarms", n, deadline)
    started = time.perf_counter()
    verdict = cv.verify(plan, engine="exact", evidence=False)
    return verdict, time.perf_counter() - started


def random_routes(count: int) -> int:
    """How often each route answers on ``count`` random plans (exact == zone checked on each)."""
    from hypothesis import HealthCheck, given, settings

    from circa_verify.zones.engine import verify_zone
    from circa_verify.zones.exact import verify_exact

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
    from test_exact import plans

    routes: Counter = Counter()
    seconds: Counter = Counter()
    disagreements = []

    @settings(max_examples=count, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(plans())
    def one(plan):
        started = time.perf_counter()
        verdict = verify_exact(plan)
        elapsed = time.perf_counter() - started
        key = (verdict.route, "verified" if verdict.verified else "violation")
        routes[key] += 1
        seconds[key] += elapsed
        if verdict.verified is not verify_zone(plan).verified:
            disagreements.append(plan)

    one()
    total = sum(routes.values())
    print(f"{total} random plans; exact != zone on {len(disagreements)}")
    print("| route | verdict | plans | share | mean seconds |")
    print("|---|---|---|---|---|")
    for (route, verdict), n in sorted(routes.items()):
        print(f"| {route} | {verdict} | {n} | {100 * n / total:.1f} % | {seconds[(route, verdict)] / n:.3f} |")
    return 1 if disagreements else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=[4, 8, 10, 13])
    parser.add_argument("--random", type=int, metavar="K", help="K random plans: how often each route answers")
    args = parser.parse_args(argv)
    if args.random:
        return random_routes(args.random)
    print("| N | deadline | verdict | route | seconds | zones explored (cut search) |")
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        threshold = math.floor(alarms_latency_threshold(n))
        for deadline in (threshold + 1, threshold):
            verdict, seconds = run(n, deadline)
            label = "D* + 1" if deadline > threshold else "D*"
            zones = verdict.stats.get("restricted zones explored", "-")
            print(f"| {n} | {label} = {deadline} s | {'verified' if verdict.verified else 'violation'} "
                  f"| {verdict.route} | {seconds:.2f} | {zones} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
