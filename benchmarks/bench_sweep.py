"""Sweep and campaign benchmark (issue 16): a design-space sweep of at
least 200 points and a simulation campaign, points (runs) per second with
1 and 2 local workers and through a Dask cluster started here by the
command-line tools (``dask scheduler`` + ``dask worker --nworkers 2`` on
loopback), side by side in one run; and the overhead per point: the wall
time of the study over the sum of its points' own verification times.

    python benchmarks/bench_sweep.py [--runs 1000000] [--model PLAN.yaml] [--horizon TIME] [--skip-sweep] [--skip-campaign]

The sweep: the alarms family N = 4 at D* + 1, ``min-delay(alarm-4-missed)``
from 30 s to 40 s by 0.5 s (21 values) times ``wcet(answer-1)`` from 0.5 s to
1.4 s by 0.1 s (10 values): 210 points, latency engine. The campaign:
``--model`` (default ``models/rover.yaml``), first in one process without Dask. Each configuration's verdicts (reports) are checked
equal to the first one's. A script, not a test: it prints wall-clock figures.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from circa_verify import api  # noqa: E402
from circa_verify.cli.common import _parse_cli_time  # noqa: E402
from circa_verify.language.families import alarms_min_whole_deadline, write_member  # noqa: E402

VARY = ["min-delay(alarm-4-missed)=30s..40s/0.5s", "wcet(answer-1)=0.5s..1.4s/0.1s"]


def _cluster() -> tuple[str, list[subprocess.Popen]]:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(sys.executable).with_name("dask"))
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, start_new_session=True)
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet)]
    procs.append(subprocess.Popen([dask, "worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard"],
                                  **quiet))
    from distributed import Client

    deadline = time.monotonic() + 120
    while True:
        try:
            with Client(address, timeout=10) as client:
                client.wait_for_workers(2, timeout=90)
            return address, procs
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        os.killpg(p.pid, signal.SIGTERM)
    for p in procs:
        p.wait(timeout=60)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1_000_000)
    parser.add_argument("--horizon", help="simulated time per run (default: the simulator's)")
    parser.add_argument("--model", default="models/rover.yaml", help="the campaign's plan (default: models/rover.yaml)")
    parser.add_argument("--skip-sweep", action="store_true")
    parser.add_argument("--skip-campaign", action="store_true")
    args = parser.parse_args()
    horizon = _parse_cli_time(args.horizon, "--horizon")
    address, procs = _cluster()
    configs = [("1 local worker", dict(workers=1)), ("2 local workers", dict(workers=2)),
               ("cluster (2 workers)", dict(scheduler=address))]
    try:
        if not args.skip_sweep:
            folder = tempfile.mkdtemp()
            plan = write_member(folder, "alarms", 4, alarms_min_whole_deadline(4) + 1)[1]
            print(f"sweep: {plan.name}, --vary {' --vary '.join(VARY)}")
            print(f"  {'where':<22}{'points':>7}{'wall s':>9}{'points/s':>10}{'sum of point s':>16}"
                  f"{'overhead/point ms':>19}")
            first = None
            for name, where in configs:
                started = time.perf_counter()
                report = api.sweep(plan, VARY, **where)
                wall = time.perf_counter() - started
                work = sum(p.seconds or 0 for p in report.points)
                workers = report.stats.get("workers", 1)
                overhead = (wall * workers - work) / len(report.points) * 1000
                verdicts = [p.verdict for p in report.points]
                first = first or verdicts
                check = "" if verdicts == first else "  MISMATCH"
                print(f"  {name:<22}{len(report.points):>7}{wall:>9.2f}{len(report.points) / wall:>10.1f}"
                      f"{work:>16.2f}{overhead:>19.1f}{check}", flush=True)
        if not args.skip_campaign:
            model = str(ROOT / args.model)
            print(f"campaign: {args.model}, {args.runs:,} runs, seed 0"
                  + (f", horizon {args.horizon}" if args.horizon else ""))
            print(f"  {'where':<22}{'runs':>10}{'wall s':>9}{'runs/s':>10}{'failures':>10}")
            started = time.perf_counter()
            alone = api.simulate(model, runs=args.runs, seed=0, horizon=horizon)
            wall = time.perf_counter() - started
            print(f"  {'1 process (no Dask)':<22}{alone.runs:>10,}{wall:>9.2f}{alone.runs / wall:>10.0f}"
                  f"{alone.failures:>10}", flush=True)
            for name, where in configs:
                started = time.perf_counter()
                report = api.simulate(model, runs=args.runs, seed=0, horizon=horizon, **where)
                wall = time.perf_counter() - started
                check = "" if replace(report, plan=None) == replace(alone, plan=None) else "  MISMATCH"
                print(f"  {name:<22}{report.runs:>10,}{wall:>9.2f}{report.runs / wall:>10.0f}"
                      f"{report.failures:>10}{check}", flush=True)
    finally:
        _stop(procs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
