"""Two source trees of circa_verify side by side, on the same workloads, in one run.

A refactoring must not make the tool slower (issue 11); the machine is
shared and its speed varies, so the only honest figure is a ratio measured
in one run, the two trees alternating on each workload. The workloads go
through the ``circa-verify`` command (its arguments are the same in every
tree), on members written once by :mod:`circa_verify.language.families`:

- the latency engine on alarms N = 13 and 16 (``--latency`` sizes) at the
  smallest whole-second deadline that verifies and one second below, a
  violation (BENCHMARKS.md, "Latency engine");
- the zone engine on alarms N = 8 at the same deadline ("Zone engine");
- DAP on the Puma family with K = 8 and 4096 shapes (``synth``, "Planner");
- the simulator, 10,000 runs on each plan of ``tests`` simulator cases
  given with ``--sim`` ("Simulator").

Each measurement is a fresh process; the figure is its CPU time (user +
system, from ``wait4``), the median of ``--repeat`` runs, and wall time and
peak memory (maximum resident set) beside it. A script that prints a table,
not a test (STYLE.md, habit 8)::

    python benchmarks/compare_trees.py OLD_TREE NEW_TREE [--repeat 3] [--only latency ...] [--latency 16 20 22 24]

``OLD_TREE`` and ``NEW_TREE`` are folders holding a ``.venv`` with that
tree installed (``python3 -m venv .venv && .venv/bin/pip install .``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from circa_verify.language import families


def _write_workloads(folder: Path, sim_plans: list[str], latency_sizes: list[int]) -> dict[str, list[str]]:
    """The command line of each workload (after ``circa-verify``)."""
    work: dict[str, list[str]] = {}
    for n in latency_sizes:
        deadline = families.alarms_min_whole_deadline(n)
        for label, d in (("verified", deadline), ("violation", deadline - 1)):
            member = folder / f"alarms-{n}-{d}"
            member.mkdir()
            _, plan = families.write_member(member, "alarms", n, d)
            work[f"latency alarms N={n} D={d} s ({label})"] = [str(plan), "--engine", "latency", "--quiet"]
    deadline = families.alarms_min_whole_deadline(8)
    _, plan = families.write_member(folder, "alarms", 8, deadline)
    work["zone alarms N=8"] = [str(plan), "--engine", "zone", "--quiet"]
    for k in (8, 4096):
        domain_text, _ = families.puma_domain_only(k, stem=f"puma-{k}")
        domain = folder / f"puma-{k}.circa"
        domain.write_text(domain_text)
        work[f"DAP puma K={k}"] = ["synth", str(domain), "-o", str(folder / f"puma-{k}-synth.yaml"),
                                   "--force", "--quiet"]
    for path in sim_plans:
        work[f"simulate {Path(path).stem}"] = ["simulate", path, "--runs", "10000", "--seed", "1", "--quiet"]
    return work


def _measure(tree: Path, argv: list[str]) -> tuple[float, float, int, float]:
    """CPU seconds, wall seconds, exit status and peak MiB of one run of the command."""
    tool = tree / ".venv" / "bin" / "circa-verify"
    started = time.perf_counter()
    process = subprocess.Popen([str(tool), *argv], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               cwd=tempfile.gettempdir())
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - started
    return usage.ru_utime + usage.ru_stime, wall, os.waitstatus_to_exitcode(status), usage.ru_maxrss / 1024


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", nargs="*", default=None, help="workload names containing these words")
    parser.add_argument("--sim", nargs="*", default=[], help="plans to simulate (10,000 runs each)")
    parser.add_argument("--latency", nargs="*", type=int, default=[13, 16], metavar="N",
                        help="alarms sizes for the latency engine (each verified and one second below)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        work = _write_workloads(Path(scratch), [str(Path(p).resolve()) for p in args.sim], args.latency)
        if args.only:
            work = {name: cmd for name, cmd in work.items() if any(word in name for word in args.only)}
        print("| workload | old CPU s | new CPU s | new/old | old wall s | new wall s | old MiB | new MiB "
              "| exit (old, new) |")
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
        for name, command in work.items():
            runs: dict[str, list[tuple[float, float, int, float]]] = {"old": [], "new": []}
            for _ in range(args.repeat):
                for side, tree in (("old", args.old), ("new", args.new)):
                    runs[side].append(_measure(tree, command))
            cpu = {side: statistics.median(r[0] for r in runs[side]) for side in runs}
            wall = {side: statistics.median(r[1] for r in runs[side]) for side in runs}
            codes = {side: sorted({r[2] for r in runs[side]}) for side in runs}
            peak = {side: max(r[3] for r in runs[side]) for side in runs}
            print(f"| {name} | {cpu['old']:.2f} | {cpu['new']:.2f} | {cpu['new'] / cpu['old']:.2f} | "
                  f"{wall['old']:.2f} | {wall['new']:.2f} | {peak['old']:.0f} | {peak['new']:.0f} | "
                  f"{codes['old']}, {codes['new']} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
