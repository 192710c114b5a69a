"""The exports on the alarms family (issue 13, item 3) against the
compositional model written by hand (``benchmarks/alarms_tchecker.py``):
what ``tck-reach -a covreach -l failure`` takes on each, measured side by
side in one run, on both sides of the exact threshold: ``D*`` (the largest
whole deadline that fails, a violation) and ``D* + 1`` (verified),
``D* + 1 = alarms_min_whole_deadline(N)``.

    python benchmarks/bench_export.py [--tck PATH] [--timeout 600] [--states-up-to 6] [--repeat 1] [N ...]

Prints a Markdown table: N, deadline, model (``compositional``, the
symbolic export ``symbolic``, the default, and the per-state export
``states`` up to ``--states-up-to``), its size, tck-reach's answer, stored
states, seconds (its RUNNING_TIME_SECONDS; with ``--repeat`` the median of
that many runs, the models taking turns; the search only), the export's
seconds over the compositional model's, the whole tck-reach process's
wall-clock seconds (reading the model included) and its peak memory
(MEMORY_MAX_RSS).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from alarms_tchecker import alarms_tchecker_model  # noqa: E402
from circa_verify.exporters.tchecker import export_tchecker  # noqa: E402
from circa_verify.language.families import alarms_min_whole_deadline, load_member  # noqa: E402

DEFAULT_TCK = ROOT.parent / "shared" / "tools" / "tchecker" / "tck-reach"


def run_tck(tck: Path, path: Path, timeout: float) -> dict[str, str]:
    """tck-reach's statistics lines as a dict (``REACHABLE``, ``STORED_STATES``, ...).

    It runs as the child of a shell that does not exec it: Linux keeps a
    process's peak memory across exec, so a tck-reach forked straight from
    this script would report this script's memory as its own."""
    started = time.perf_counter()
    try:
        run = subprocess.run(["/bin/sh", "-c", '"$0" "$@"; status=$?; exit $status', str(tck), "-a", "covreach",
                              "-l", "failure", str(path)], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"REACHABLE": f"> {timeout:g} s"}
    stats = dict(line.split(None, 1) for line in run.stdout.splitlines() if " " in line)
    stats["WALL"] = f"{time.perf_counter() - started:.2f}"
    return stats


def models(n: int, deadline: int, states_up_to: int) -> list[tuple[str, str]]:
    plan = load_member("alarms", n, deadline)
    out = [("compositional", alarms_tchecker_model(n, deadline)), ("symbolic", export_tchecker(plan))]
    if n <= states_up_to:
        out.append(("states", export_tchecker(plan, "states")))
    return out


def _size(text: str) -> str:
    size = len(text.encode())
    return f"{size / 1e6:.1f} MB" if size >= 1e6 else f"{size / 1e3:.0f} KB"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=list(range(4, 11)))
    parser.add_argument("--tck", type=Path, default=DEFAULT_TCK)
    parser.add_argument("--timeout", type=float, default=600)
    parser.add_argument("--states-up-to", type=int, default=6)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    print("| N | deadline | model | size | tck-reach | stored states | tck s | / compositional | wall s | MiB |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as folder:
        for n in args.sizes:
            verifies = alarms_min_whole_deadline(n)
            for deadline in (verifies - 1, verifies):
                written = []
                for name, text in models(n, deadline, args.states_up_to):
                    path = Path(folder) / f"{name}.tck"
                    path.write_text(text, encoding="utf-8")
                    written.append((name, text, path))
                runs: dict[str, list[dict[str, str]]] = {name: [] for name, _, _ in written}
                for _ in range(args.repeat):
                    for name, _, path in written:  # the models take turns
                        runs[name].append(run_tck(args.tck, path, args.timeout))
                seconds = {name: statistics.median(float(r["RUNNING_TIME_SECONDS"]) for r in rs)
                           for name, rs in runs.items() if all("RUNNING_TIME_SECONDS" in r for r in rs)}
                for name, text, _ in written:
                    stats = runs[name][-1]
                    answer = {"true": "failure reachable", "false": "safe"}.get(stats.get("REACHABLE", ""),
                                                                                  stats.get("REACHABLE", "?"))
                    memory = f"{int(stats['MEMORY_MAX_RSS']) / 1024:.0f}" if "MEMORY_MAX_RSS" in stats else ""
                    shown = f"{seconds[name]:.2f}" if name in seconds else ""
                    ratio = (f"{seconds[name] / seconds['compositional']:.2f}"
                             if name != "compositional" and name in seconds and seconds.get("compositional") else "")
                    print(f"| {n} | {deadline} | {name} | {_size(text)} | {answer} | {stats.get('STORED_STATES', '')} | "
                          f"{shown} | {ratio} | {stats.get('WALL', '')} | {memory} |", flush=True)


if __name__ == "__main__":
    main()
