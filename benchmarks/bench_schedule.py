"""Benchmark of the TAP scheduler (circa_verify.synthesis.schedule): success rates and
times by density band on random unit-runtime pinwheel instances, and the
largest instance solved within 10 s.

    python benchmarks/bench_schedule.py [--per-band N] [--seed S]

Prints Markdown tables (the "## Scheduler" section of BENCHMARKS.md).
Every loop found is checked by bounds.max_separations inside find_loop.
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from fractions import Fraction as F

from circa_verify.synthesis.schedule import find_unit_loop

BANDS = [(F(0), F(1, 2)), (F(1, 2), F(2, 3)), (F(2, 3), F(3, 4)), (F(3, 4), F(5, 6)),
         (F(5, 6), F(9, 10)), (F(9, 10), F(1))]


def instance_in_band(rng: random.Random, low: F, high: F, max_taps: int = 10, wmax: int = 50) -> list[int]:
    while True:
        n = rng.randint(2, max_taps)
        windows = [rng.randint(2, wmax) for _ in range(n)]
        if low < sum(F(1, w) for w in windows) <= high:
            return windows


def band_table(per_band: int, per_band_high: int, seed: int) -> str:
    rng = random.Random(seed)
    rows = ["| density band | instances | loop found | none exists (proved) | unknown | mean time | max time | methods |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    print(rows[0], rows[1], sep="\n", flush=True)
    for low, high in BANDS:
        count = per_band if high <= F(5, 6) else per_band_high
        found = none = unknown = 0
        times = []
        methods: dict[str, int] = {}
        for _ in range(count):
            windows = instance_in_band(rng, low, high)
            started = time.perf_counter()
            result = find_unit_loop(windows, explain=False)
            times.append(time.perf_counter() - started)
            methods[result.method] = methods.get(result.method, 0) + 1
            if result.exists is True:
                found += 1
            elif result.exists is False:
                none += 1
            else:
                unknown += 1
        method_text = ", ".join(f"{name} {count}" for name, count in sorted(methods.items(), key=lambda kv: -kv[1]))
        rows.append(f"| ({float(low):.3f}, {float(high):.3f}] | {count} | {found} | {none} | {unknown} | "
                    f"{statistics.mean(times) * 1000:.1f} ms | {max(times) * 1000:.0f} ms | {method_text} |")
        print(rows[-1], flush=True)
    return "\n".join(rows)


def largest_table(seed: int, limit: float = 10.0) -> str:
    """Double the number of TAPs until one instance takes more than ``limit``."""
    rows = ["| target density | TAPs | windows | time | method | loop length |", "| --- | --- | --- | --- | --- | --- |"]
    for target in (F(1, 2), F(3, 4)):
        rng = random.Random(seed)
        n = 16
        best = None
        while n <= 1 << 16:
            # windows spread over [n, 8n], scaled to the target density
            windows = [rng.randint(n, 8 * n) for _ in range(n)]
            total = sum(F(1, w) for w in windows)
            factor = total / target
            windows = [max(2, -(-w * factor.numerator // factor.denominator)) for w in windows]
            started = time.perf_counter()
            result = find_unit_loop(windows, explain=False, exact_limit=20_000)
            elapsed = time.perf_counter() - started
            if elapsed > limit or not result.schedulable:
                rows.append(f"| {float(target):.2f} | {n} | {min(windows)}..{max(windows)} | {elapsed:.2f} s | "
                            f"{result.method} ({'found' if result.schedulable else 'not found'}) | - |")
                break
            best = (n, windows, elapsed, result)
            n *= 2
        if best is not None:
            n, windows, elapsed, result = best
            rows.append(f"| {float(target):.2f} | **{n}** (largest within {limit:.0f} s) | {min(windows)}..{max(windows)} | "
                        f"{elapsed:.2f} s | {result.method} | {len(result.loop)} |")
    return "\n".join(rows)


def taps_table() -> str:
    """The TAP compiler on the verified plans of models/ and the TAP cases of tests/cases/."""
    from pathlib import Path

    from circa_verify.latency.engine import verify_latency
    from circa_verify.language.plan import load_plan
    from circa_verify.synthesis.taps import compile_taps

    root = Path(__file__).parents[1]
    rows = ["| plan | rules -> TAPs | reachable states | path inequalities | loop | density | compile s | loop found, plan re-verified |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    taps_cases = [root / "tests" / "cases" / name for name in ("merge.yaml", "puma-tight.yaml", "puma-fig3.yaml")]
    for path in sorted(list((root / "models").glob("*.yaml")) + taps_cases):
        plan = load_plan(str(path))
        if plan.rules is None or not verify_latency(plan).verified:
            continue
        started = time.perf_counter()
        report = compile_taps(plan)
        elapsed = time.perf_counter() - started
        loop = " ".join(map(str, report.schedule.loop)) if report.schedulable else "none"
        density = f"{float(report.schedule.density):.3f}" if report.schedule else "-"
        rows.append(f"| {path.relative_to(root)} | {len(plan.rules)} -> {len(report.taps)} | {report.reachable_states} | "
                    f"{len(report.inequalities)} | {loop} | {density} | {elapsed:.2f} | "
                    f"{'yes' if report.schedulable else 'no'} |")
    return "\n".join(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-band", type=int, default=100, help="instances per band up to 5/6")
    parser.add_argument("--per-band-high", type=int, default=30, help="instances per band above 5/6")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    print(f"Random unit-runtime instances, 2-10 TAPs, windows 2..50, seed {args.seed}:\n")
    band_table(args.per_band, args.per_band_high, args.seed)
    print("\nLargest instance solved within 10 s (TAP count doubled until one takes longer):\n")
    print(largest_table(args.seed), flush=True)
    print("\nThe TAP compiler on the verified plans of models/ and the TAP cases of tests/cases/:\n")
    print(taps_table(), flush=True)


if __name__ == "__main__":
    main()
