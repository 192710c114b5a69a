"""The exports on the alarms family (issue 13, item 3): size of the
TChecker model and what ``tck-reach -a covreach -l failure`` takes on it,
the per-state encoding (``--encoding states``) beside the symbolic one (the
default), both measured in one run, on both sides of the exact threshold:
``D*`` (the largest whole deadline that fails, a violation) and ``D* + 1``
(verified), ``D* + 1 = alarms_min_whole_deadline(N)``.

    python benchmarks/bench_export.py [--tck PATH] [--timeout 300] [--states-up-to 7] [N ...]

Prints a Markdown table: N, deadline, encoding, export seconds, model size,
tck-reach's answer, stored states, seconds (its RUNNING_TIME_SECONDS) and
peak memory. The per-state encoding is skipped above ``--states-up-to``
(alarms N = 8 is ~60 MB of model text, N = 10 924 MB).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from circa_verify.exporters.tchecker import export_tchecker  # noqa: E402
from circa_verify.language.families import alarms_min_whole_deadline, load_member  # noqa: E402

DEFAULT_TCK = ROOT.parent / "shared" / "tools" / "tchecker" / "tck-reach"


def run_tck(tck: Path, text: str, timeout: float) -> dict[str, str]:
    with tempfile.NamedTemporaryFile("w", suffix=".tck", delete=False) as handle:
        handle.write(text)
    try:
        run = subprocess.run([str(tck), "-a", "covreach", "-l", "failure", handle.name],
                             capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"REACHABLE": f"> {timeout:g} s"}
    finally:
        Path(handle.name).unlink()
    return dict(line.split(None, 1) for line in run.stdout.splitlines() if " " in line)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=list(range(4, 11)))
    parser.add_argument("--tck", type=Path, default=DEFAULT_TCK)
    parser.add_argument("--timeout", type=float, default=300)
    parser.add_argument("--states-up-to", type=int, default=7)
    args = parser.parse_args()
    print("| N | deadline | encoding | export s | model | tck-reach | stored states | tck s | MiB |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for n in args.sizes:
        verifies = alarms_min_whole_deadline(n)
        for deadline in (verifies - 1, verifies):
            plan = load_member("alarms", n, deadline)
            for encoding in ("states", "symbolic"):
                if encoding == "states" and n > args.states_up_to:
                    print(f"| {n} | {deadline} | {encoding} | - | - | not run | | | |", flush=True)
                    continue
                started = time.perf_counter()
                text = export_tchecker(plan, encoding)
                seconds = time.perf_counter() - started
                size = len(text.encode())
                shown = f"{size / 1e6:.1f} MB" if size >= 1e6 else f"{size / 1e3:.0f} KB"
                stats = run_tck(args.tck, text, args.timeout)
                answer = {"true": "failure reachable", "false": "safe"}.get(stats.get("REACHABLE", ""),
                                                                              stats.get("REACHABLE", "?"))
                memory = f"{int(stats['MEMORY_MAX_RSS']) / 1024:.0f}" if "MEMORY_MAX_RSS" in stats else ""
                tck_seconds = f"{float(stats['RUNNING_TIME_SECONDS']):.2f}" if "RUNNING_TIME_SECONDS" in stats else ""
                print(f"| {n} | {deadline} | {encoding} | {seconds:.2f} | {shown} | {answer} | "
                      f"{stats.get('STORED_STATES', '')} | {tck_seconds} | {memory} |", flush=True)


if __name__ == "__main__":
    main()
