"""The zone engine beside TChecker (issue 13, items 2 and 3), side by side
in one run: on the alarms family at ``D* + 1`` (verified) and ``D*`` (a
violation), ``D* + 1 = alarms_min_whole_deadline(N)``, for each N

- the zone engine (``verify_zone``, in a fresh process so that its peak
  memory is its own): locations, zones stored, seconds, MiB;
- ``tck-reach -a covreach -l failure`` on the compositional model written
  by hand (:mod:`alarms_tchecker`): stored states, seconds, MiB;
- ``tck-reach`` on the exported model (``circa-verify export --to
  tchecker``, the symbolic encoding): the same figures.

Seconds are wall-clock of the search (the zone engine's ``seconds`` stat,
tck-reach's ``RUNNING_TIME_SECONDS``); the ratio column is zone engine
seconds over tck-reach's on the compositional model. The three runs of a
member follow each other, so they see the same machine load.

    python benchmarks/bench_peer.py [--tck PATH] [--timeout 600] [--side both|verified|violation] [N ...]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

from alarms_tchecker import alarms_tchecker_model  # noqa: E402
from bench_export import run_tck  # noqa: E402

from circa_verify.exporters.tchecker import export_tchecker  # noqa: E402
from circa_verify.language.families import alarms_min_whole_deadline, load_member  # noqa: E402

DEFAULT_TCK = ROOT.parent / "shared" / "tools" / "tchecker" / "tck-reach"

_ZONE_RUN = """
import json, resource, sys
from circa_verify.language.families import load_member
from circa_verify.zones.engine import verify_zone
verdict = verify_zone(load_member("alarms", int(sys.argv[1]), int(sys.argv[2])), goals=False)
stats = dict(verdict.stats, verified=verdict.verified,
             mib=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
print(json.dumps(stats))
"""


def zone_engine(n: int, deadline: int, timeout: float) -> dict:
    try:
        # through a shell that does not exec it, as run_tck does: a peak memory survives exec
        run = subprocess.run(["/bin/sh", "-c", '"$0" "$@"; status=$?; exit $status', sys.executable, "-c",
                              _ZONE_RUN, str(n), str(deadline)], capture_output=True,
                             text=True, timeout=timeout, cwd=ROOT)
    except subprocess.TimeoutExpired:
        return {"timeout": timeout}
    if run.returncode != 0:
        raise SystemExit(f"the zone engine failed on N={n}, D={deadline}:\n{run.stderr}")
    return json.loads(run.stdout.strip().splitlines()[-1])


def tck_reach(tck: Path, text: str, timeout: float) -> dict[str, str]:
    """:func:`bench_export.run_tck` on ``text`` written to a file."""
    with tempfile.NamedTemporaryFile("w", suffix=".tck", delete=False) as handle:
        handle.write(text)
    try:
        return run_tck(tck, Path(handle.name), timeout)
    finally:
        Path(handle.name).unlink()


def _tck_cells(stats: dict[str, str]) -> tuple[str, str, str, str, float | None]:
    if "RUNNING_TIME_SECONDS" not in stats:  # timed out: run_tck says "> T s"
        return "", "", stats.get("REACHABLE", "?"), "", None
    answer = {"true": "failure reachable", "false": "safe"}.get(stats.get("REACHABLE", ""), "?")
    seconds = float(stats["RUNNING_TIME_SECONDS"])
    return (answer, f"{int(stats['STORED_STATES']):,}", f"{seconds:.2f}",
            f"{int(stats['MEMORY_MAX_RSS']) / 1024:.0f}", seconds)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sizes", nargs="*", type=int, default=list(range(4, 12)))
    parser.add_argument("--tck", type=Path, default=DEFAULT_TCK)
    parser.add_argument("--timeout", type=float, default=600)
    parser.add_argument("--side", choices=("both", "verified", "violation"), default="both")
    args = parser.parse_args(argv)
    print("| N | D | verdict | zone: locations | zones stored | s | MiB | compositional: states | s | MiB "
          "| export: states | s | MiB | zone / compositional |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n in args.sizes:
        verifies = alarms_min_whole_deadline(n)
        deadlines = {"both": (verifies, verifies - 1), "verified": (verifies,), "violation": (verifies - 1,)}[args.side]
        for deadline in deadlines:
            zone = zone_engine(n, deadline, args.timeout)
            composed = _tck_cells(tck_reach(args.tck, alarms_tchecker_model(n, deadline), args.timeout))
            exported = _tck_cells(tck_reach(args.tck, export_tchecker(load_member("alarms", n, deadline)),
                                            args.timeout))
            if "timeout" in zone:
                zone_cells = ["", "", f"> {zone['timeout']:g}", ""]
                verdict, ratio = "?", ""
            else:
                zone_cells = [f"{zone['locations']:,}", f"{zone['zones stored']:,}", f"{zone['seconds']:.2f}",
                              f"{zone['mib']:.0f}"]
                verdict = "verified" if zone["verified"] else "violation"
                for answer in (composed[0], exported[0]):
                    if answer and answer != {"verified": "safe", "violation": "failure reachable"}[verdict]:
                        raise SystemExit(f"N={n}, D={deadline}: tck-reach says {answer}, the zone engine {verdict}")
                ratio = f"{zone['seconds'] / composed[4]:.2f}" if composed[4] else ""
            print(f"| {n} | {deadline} | {verdict} | " + " | ".join(zone_cells) + " | "
                  + " | ".join(composed[1:4]) + " | " + " | ".join(exported[1:4]) + f" | {ratio} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
