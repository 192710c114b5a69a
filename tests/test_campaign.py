"""``simulate --workers/--scheduler`` (issue 16, item 5): a campaign split
into seeded batches on a real Dask cluster on loopback gives the same
report, exactly, as the single-process simulation, however many workers."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from distributed import LocalCluster

import circa_verify.api as api
from circa_verify.cli import main
from circa_verify.studies.campaign import batches, merge_reports
from circa_verify.simulator.engine import simulate

ROOT = Path(__file__).resolve().parent.parent
FAILING = str(ROOT / "models" / "cassini-reactive.yaml")   # fails in some runs: traces to merge


@pytest.fixture(scope="module")
def cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", timeout=60) as running:
        yield running.scheduler_address


def _without_plan(report):
    return replace(report, plan=None)


def test_a_distributed_campaign_equals_the_single_process_one(cluster):
    alone = api.simulate(FAILING, runs=600, seed=7)
    spread = api.simulate(FAILING, runs=600, seed=7, scheduler=cluster)
    assert alone.failures > 10   # traces to merge, more than a report keeps
    assert _without_plan(spread) == _without_plan(alone)
    assert spread.failing_runs == alone.failing_runs and [t.steps for t in spread.traces] == \
        [t.steps for t in alone.traces]


def test_the_same_seed_gives_the_same_summary_with_one_or_two_local_workers(capsys):
    summaries = []
    for workers in ("1", "2"):
        assert main(["simulate", FAILING, "--runs", "300", "--seed", "3", "--workers", workers]) == 1
        summaries.append(capsys.readouterr().out)
    assert main(["simulate", FAILING, "--runs", "300", "--seed", "3"]) == 1
    assert summaries == [capsys.readouterr().out] * 2 and "FAILURE" in summaries[0]


def test_cli_json_of_a_campaign_equals_the_single_process_json(cluster, capsys):
    assert main(["simulate", FAILING, "--runs", "400", "--seed", "11", "--format", "json"]) == 1
    alone = json.loads(capsys.readouterr().out)
    assert main(["simulate", FAILING, "--runs", "400", "--seed", "11", "--format", "json",
                 "--scheduler", cluster]) == 1
    assert json.loads(capsys.readouterr().out) == alone


def test_any_split_of_the_runs_merges_to_the_same_report():
    plan = api.load_plan(FAILING)
    alone = simulate(plan, runs=200, seed=5)
    for split in (batches(200, 1), batches(200, 7), [(0, 150), (150, 50)]):
        parts = [simulate(plan, runs=count, seed=5, first_run=first) for first, count in split]
        assert _without_plan(merge_reports(parts)) == _without_plan(alone)
