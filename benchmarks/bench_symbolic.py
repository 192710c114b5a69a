"""Benchmark of the symbolic state sets (issue 3): the untimed transition
closure of a scaled family, on each BDD backend, for growing sizes.

The family ``alarms(N)``: N independent alarms, each ``off -> on -> handled``
(an event raises it and lights its lamp, an action handles it and puts the
lamp out); no controller. From all-off the closure has exactly ``3**N``
states. The features are declared alarms first, lamps after, so the
declaration order separates each alarm from its lamp: the greedy order of
:mod:`circa_verify.symbolic.encoding` must bring them together.

Each measurement runs in a fresh subprocess (peak RSS is per run; a run
over 60 CPU seconds is killed: the machine is shared, so CPU time, not wall
time, is the figure and the limit). Usage::

    python benchmarks/bench_symbolic.py             # the backend table
    python benchmarks/bench_symbolic.py --encoding  # binary vs one-hot, greedy vs declared order
    python benchmarks/bench_symbolic.py --one cudd 13 [binary|onehot] [greedy|declared] [chaining|bfs]

A script that prints tables, not a test (STYLE.md, habit 8).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from fractions import Fraction

from circa_verify.language.model import Domain, Feature, Kind, Literal, Outcome, Transition
from circa_verify.symbolic import available_backends, make_space
from circa_verify.symbolic.encoding import build_encoding
from circa_verify.symbolic.pyeda_backend import PyedaSpace
from circa_verify.symbolic.reach import reachable, reachable_layers

#: pyeda with its own ``&``, ``|``, ``~`` (no memo): the package as it is
RAW_PYEDA = "pyeda-raw"


class _RawPyeda(PyedaSpace):
    memoized = False


SIZES = (2, 4, 6, 8, 10, 12, 13, 16, 20, 24, 32, 40, 48, 64, 96, 128)
LIMIT = 60.0


def alarms(n: int) -> Domain:
    """The benchmark family member with ``n`` alarms (``3**n`` reachable states)."""

    def is_(feature: str, value: str) -> Literal:
        return Literal(feature, frozenset({value}))

    features = tuple(Feature(f"alarm{i}", ("off", "on", "handled")) for i in range(n))
    features += tuple(Feature(f"lamp{i}", ("nil", "T")) for i in range(n))
    transitions = []
    for i in range(n):
        alarm, lamp = f"alarm{i}", f"lamp{i}"
        transitions.append(Transition(f"raise{i}", Kind.EVENT, (is_(alarm, "off"),), (Outcome(((alarm, "on"), (lamp, "T"))),)))
        transitions.append(
            Transition(
                f"handle{i}",
                Kind.ACTION,
                (is_(alarm, "on"),),
                (Outcome(((alarm, "handled"), (lamp, "nil"))),),
                wcet=Fraction(1, 100),
            )
        )
    initial = tuple(is_(f"alarm{i}", "off") for i in range(n)) + tuple(is_(f"lamp{i}", "nil") for i in range(n))
    return Domain(f"alarms-{n}", "<benchmark>", features, initial, (), tuple(transitions))


def run_one(backend: str, n: int, encoding: str = "binary", order: str = "greedy", strategy: str = "chaining") -> dict:
    """One measurement in this process: build the space, compute the closure."""
    domain = alarms(n)
    package = "pyeda" if backend == RAW_PYEDA else backend
    make_space([("warm-up", ("a", "b"))], package)  # the package's import is not timed
    start, cpu_start = time.perf_counter(), time.process_time()
    chosen = domain.feature_names if order == "declared" else None
    if backend == RAW_PYEDA:
        features = [(f.name, f.values) for f in domain.features]
        space = _RawPyeda(build_encoding(features, domain.transitions, kind=encoding, order=chosen))
    else:
        space = make_space(domain, backend, encoding=encoding, order=chosen)
    initial = space.conjunction(domain.initial)
    if strategy == "bfs":
        layers = reachable_layers(space, initial, domain.transitions)
        reached = space.union_all(layers)
    else:
        reached = reachable(space, initial, domain.transitions)
    seconds = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    states = space.count(reached)
    if states != 3**n:
        raise RuntimeError(f"alarms({n}) on {backend}: {states} states, expected {3 ** n}")
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {"states": states, "nodes": space.node_count(reached), "seconds": seconds, "cpu": cpu, "peak_mib": peak_kib / 1024}


def _limit_cpu() -> None:
    resource.setrlimit(resource.RLIMIT_CPU, (int(LIMIT), int(LIMIT) + 5))


def measure(backend: str, n: int, *options: str) -> dict | None:
    """``run_one`` in a fresh interpreter; None if over :data:`LIMIT` CPU
    seconds (the machine is shared: CPU time, not wall time, is the limit)."""
    command = [sys.executable, __file__, "--one", backend, str(n), *options]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=20 * LIMIT, preexec_fn=_limit_cpu)
    except subprocess.TimeoutExpired:
        return None
    if done.returncode < 0:  # SIGXCPU / SIGKILL: over the CPU limit
        return None
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def machine() -> str:
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"nproc {len(os.sched_getaffinity(0))}, {model}, Python {sys.version.split()[0]}"


def row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def backend_table() -> None:
    print(f"machine: {machine()}; each run in a fresh process, limit {LIMIT:.0f} s CPU")
    print(f"(a strategy whose last run took over {LIMIT / 4:.0f} s CPU is skipped on larger sizes)")
    print("closure: chaining = reachable(), BFS = reachable_layers(); CPU s (wall s)")
    print(row(["backend", "alarms N", "reachable states", "BDD nodes", "chaining", "BFS", "peak RSS MiB"]))
    print(row(["---"] * 7))
    finished: dict[str, dict[str, dict[int, float]]] = {}
    backends = available_backends() + ((RAW_PYEDA,) if "pyeda" in available_backends() else ())
    for backend in backends:
        finished[backend] = {"chaining": {}, "bfs": {}}
        over: set[str] = set()
        skipped: set[str] = set()
        for n in SIZES:
            results = {}
            for strategy in ("chaining", "bfs"):
                if strategy in over or strategy in skipped:
                    continue
                result = measure(backend, n, "binary", "greedy", strategy)
                if result is None:
                    over.add(strategy)
                    continue
                results[strategy] = result
                finished[backend][strategy][n] = result["cpu"]
                if result["cpu"] > LIMIT / 4:
                    # every size step at least doubles this cost: the next
                    # size would run out of time, and take minutes on a busy machine
                    skipped.add(strategy)

            def cell(strategy: str) -> str:
                if strategy not in results:
                    return f"> {LIMIT:.0f}" if strategy in over else "skipped"
                r = results[strategy]
                return f"{r['cpu']:.3f} ({r['seconds']:.3f})"

            if not results:
                if over:
                    print(row([backend, str(n), f"{3 ** n:,}", "-", cell("chaining"), cell("bfs"), "-"]), flush=True)
                break
            any_result = next(iter(results.values()))
            peak = max(r["peak_mib"] for r in results.values())
            print(
                row([backend, str(n), f"{any_result['states']:,}", str(any_result["nodes"]), cell("chaining"), cell("bfs"), f"{peak:.0f}"]),
                flush=True,
            )
    cudd = finished.get("cudd", {"chaining": {}, "bfs": {}})
    for strategy in ("chaining", "bfs"):
        big = [n for n, t in sorted(cudd[strategy].items()) if 3**n >= 2**20 and t < 1.0]
        if big:
            n = big[-1]
            print(f"cudd {strategy}: alarms({n}) has {3 ** n:,} >= 2^20 reachable states, closure in {cudd[strategy][n]:.3f} s CPU")
    for slow in ("pyeda", RAW_PYEDA, "autoref"):
        for strategy in ("chaining", "bfs"):
            common = sorted(set(finished.get(slow, {}).get(strategy, {})) & set(cudd[strategy]))
            if common:
                n = common[-1]
                ratio = finished[slow][strategy][n] / cudd[strategy][n]
                print(f"{slow}/cudd {strategy} CPU time on the largest size both finish within {LIMIT:.0f} s (N = {n}): {ratio:.0f}x")


def encoding_table() -> None:
    print(f"machine: {machine()}; cudd, chaining closure unless noted")
    print(row(["alarms N", "reachable states", "variant", "BDD nodes", "CPU s", "wall s"]))
    print(row(["---"] * 6))
    variants = [
        ("binary", "greedy", "chaining"),
        ("onehot", "greedy", "chaining"),
        ("binary", "declared", "chaining"),
        ("binary", "greedy", "bfs"),
        ("onehot", "greedy", "bfs"),
    ]
    stopped: set[tuple[str, ...]] = set()
    for n in (8, 13, 20, 32):
        for variant in variants:
            label = " ".join(variant)
            if variant in stopped:
                print(row([str(n), f"{3 ** n:,}", label, "-", "skipped", "-"]))
                continue
            result = measure("cudd", n, *variant)
            if result is None:
                stopped.add(variant)
                print(row([str(n), f"{3 ** n:,}", label, "-", f"> {LIMIT:.0f}", "-"]))
                continue
            if result["cpu"] > LIMIT / 4:
                stopped.add(variant)
            print(row([str(n), f"{result['states']:,}", label, str(result["nodes"]), f"{result['cpu']:.3f}", f"{result['seconds']:.3f}"]), flush=True)


def main(argv: list[str]) -> int:
    if argv[:1] == ["--one"]:
        backend, n, *options = argv[1:]
        print(json.dumps(run_one(backend, int(n), *options)))
        return 0
    if argv[:1] == ["--encoding"]:
        encoding_table()
        return 0
    backend_table()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
