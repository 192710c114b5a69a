"""Scaling of the latency engine on the alarms family (issue 4).

For each N, bisection over whole seconds finds the smallest deadline that
the engine verifies, and checks that one second less is a violation; then
prints, for that member: reachable world states, finest plan-graph nodes
(state, ghost), arcs, the coarse graph's nodes, refinements, threshold sets,
outer iterations and seconds, wall-clock and CPU (verified run, and the
violating run one second below; the plan is built outside the timing).

    python benchmarks/bench_latency.py [--backend cudd] [N ...]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from deadline_search import smallest_whole_deadline  # noqa: E402

from circa_verify.language.families import load_member  # noqa: E402
from circa_verify.latency.engine import verify_latency  # noqa: E402


def run(n: int, deadline: int, backend: str):
    """The verdict, wall-clock seconds and CPU seconds of one run."""
    plan = load_member("alarms", n, deadline)
    started, cpu = time.perf_counter(), time.process_time()
    verdict = verify_latency(plan, backend=backend)
    return verdict, time.perf_counter() - started, time.process_time() - cpu


def smallest_deadline(n: int, backend: str) -> int:
    """Bisection over whole seconds (verified is monotone in the deadline)."""
    return smallest_whole_deadline(lambda deadline: run(n, deadline, backend)[0].verified)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="cudd")
    parser.add_argument("sizes", nargs="*", type=int, default=[2, 4, 6, 8, 10, 12, 13, 14])
    args = parser.parse_args(argv)
    print(f"backend: {args.backend}")
    print("| N | smallest deadline | reachable states | plan-graph nodes | arcs | coarse nodes | refinements "
          "| thresholds | iterations | seconds (verified): wall / CPU | deadline - 1 s | seconds (violation): wall / CPU |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        deadline = smallest_deadline(n, args.backend)
        verdict, seconds, cpu = run(n, deadline, args.backend)
        below, below_seconds, below_cpu = run(n, deadline - 1, args.backend)
        if not verdict.verified or below.verified:
            raise SystemExit(f"N={n}: bisection is inconsistent")
        s = {key: ("-" if value is None else value) for key, value in verdict.stats.items()}

        def num(key: str) -> str:
            value = s.get(key, "-")
            return f"{value:,}" if isinstance(value, int) else str(value)

        print(f"| {n} | {deadline} s | {num('reachable_states')} | {num('nodes')} | {num('arcs')} | "
              f"{num('coarse_nodes')} | {num('refinements')} | {num('thresholds')} | {num('iterations')} | "
              f"{seconds:.2f} / {cpu:.2f} | violation ({below.trace.reason.kind}) | "
              f"{below_seconds:.2f} / {below_cpu:.2f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
