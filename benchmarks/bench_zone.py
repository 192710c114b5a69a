"""Scaling of the zone engine on the alarms family (issues 4 and 5).

N alarms ring once each (off -> on -> handled), each missed after a
deadline D, one answer action per alarm (WCET 1 s, so R = N + 1 s with the
default loop), rule k serving alarm k when every lower alarm is not on
(circa_verify.language.families.alarms). For each N the script finds the smallest whole
second deadline the zone engine verifies (bisection, or for larger N the
bound predicted by the smaller members, checked at D and D - 1 s), then
prints for that member the zone engine's locations, zones explored, zones
stored, successors and seconds, beside the latency engine on the same
member and the latency engine's own smallest deadline. It stops after the
first N where either engine takes more than the time limit.

    python benchmarks/bench_zone.py [--limit 60] [--no-latency] [N ...]
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from deadline_search import smallest_whole_deadline  # noqa: E402

from circa_verify.language.families import load_member  # noqa: E402
from circa_verify.latency.engine import verify_latency  # noqa: E402
from circa_verify.zones.engine import verify_zone  # noqa: E402


@functools.lru_cache(maxsize=None)
def zone(n: int, deadline: int):
    """The zone engine on one member (each member runs once)."""
    started = time.perf_counter()
    verdict = verify_zone(load_member("alarms", n, deadline))
    return verdict, time.perf_counter() - started


@functools.lru_cache(maxsize=None)
def latency(n: int, deadline: int):
    """The latency engine on one member (each member runs once)."""
    started = time.perf_counter()
    verdict = verify_latency(load_member("alarms", n, deadline), backend="cudd")
    return verdict, time.perf_counter() - started


def smallest(run, n: int, guess: int | None) -> int:
    """Smallest whole-second deadline that ``run`` verifies (verified is
    monotone in the deadline); with a guess, only D and D - 1 are run."""
    return smallest_whole_deadline(lambda deadline: run(n, deadline)[0].verified, guess)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=float, default=60.0, help="stop after a run longer than this (seconds)")
    parser.add_argument("--no-latency", action="store_true")
    parser.add_argument("sizes", nargs="*", type=int, default=list(range(1, 12)))
    args = parser.parse_args(argv)
    with_latency = not args.no_latency
    print("| N | smallest D (zone) | zone: locations | zones explored | zones stored | successors | zone s "
          "| distinct zones | zone at D - 1 s | latency at D | latency s | smallest D (latency) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        guess = (2 * n - 1) * (n + 1) + 1 if n > 4 else None
        deadline = smallest(zone, n, guess)
        verdict, seconds = zone(n, deadline)
        below, _ = zone(n, deadline - 1)
        if not verdict.verified or below.verified:
            raise SystemExit(f"N={n}: inconsistent deadline search")
        s = verdict.stats
        lat_text, lat_seconds, lat_deadline = "-", 0.0, "-"
        if with_latency:
            lat, lat_seconds = latency(n, deadline)
            lat_text = "verified" if lat.verified else f"violation ({lat.trace.reason.kind})"
            if lat_seconds <= args.limit:
                lat_deadline = f"{smallest(latency, n, None)} s"
        print(f"| {n} | {deadline} s | {s['locations']:,} | {s['zones explored']:,} | {s['zones stored']:,} | "
              f"{s['successors']:,} | {seconds:.2f} | {s['distinct zones']:,} | violation ({below.trace.reason.kind}) | {lat_text} | "
              f"{lat_seconds:.2f} | {lat_deadline} |", flush=True)
        if seconds > args.limit or lat_seconds > args.limit:
            break
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
