"""Engine ``exact`` on the alarms family (issue 13, item 1).

For each N: the member at ``D* + 1`` (verified) and at ``D*`` (a violation),
``D* = (2N - 1)(N + 1)`` s (:func:`circa_verify.language.families.alarms_latency_threshold`),
verified through :func:`circa_verify.verify` with ``engine="exact"``: the
verdict, the route that answered, wall-clock seconds (the plan is built
outside the timing) and the zones the cut search explored.

    python benchmarks/bench_exact.py [N ...]
"""

from __future__ import annotations

import argparse
import math
import time

import circa_verify as cv
from circa_verify.language.families import alarms_latency_threshold, load_member


def run(n: int, deadline: int):
    """The verdict and the wall-clock seconds of one exact run."""
    plan = load_member("alarms", n, deadline)
    started = time.perf_counter()
    verdict = cv.verify(plan, engine="exact", evidence=False)
    return verdict, time.perf_counter() - started


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=[4, 8, 10, 13])
    args = parser.parse_args(argv)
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
