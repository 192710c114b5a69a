"""``circa-verify sweep`` (issue 16): a grid of timing parameters, each
point verified in full on a real Dask cluster on loopback (no mock): the
local pool of worker processes, a ``LocalCluster`` the test starts, and the
``dask scheduler`` / ``dask worker`` command-line tools. Every cluster is
closed by its fixture, and every wait has a timeout."""

from __future__ import annotations

import csv
import functools
import io
import json
import os
import signal
import socket
import subprocess
import sys
import time
from fractions import Fraction
from pathlib import Path

import cloudpickle
import pytest
from distributed import Client, LocalCluster

import circa_verify.api as api
from circa_verify.cli import main
from circa_verify.language.families import alarms_latency_threshold, alarms_min_whole_deadline, write_member
from circa_verify.margins import plan_parameters, with_value
from circa_verify.studies import parse_axes, run_sweep
from circa_verify.studies.runner import evaluate_point

ROOT = Path(__file__).resolve().parent.parent
PUMA = str(ROOT / "models" / "puma.yaml")
DASK = Path(sys.executable).with_name("dask")
# The test's own verify functions travel to the workers by value.
cloudpickle.register_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def cluster():
    """A scheduler and two worker processes on loopback, closed at the end."""
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address="127.0.0.1:0",
                      timeout=60) as running:
        yield running.scheduler_address


@pytest.fixture(scope="module")
def alarms4(tmp_path_factory) -> Path:
    """The alarms family N = 4 at deadline D* + 1 (D*: the least whole deadline that verifies)."""
    return write_member(tmp_path_factory.mktemp("alarms"), "alarms", 4, alarms_min_whole_deadline(4) + 1)[1]


def one_by_one(plan_path: str, assignments: dict[str, Fraction], engine: str = "latency"):
    """The verdict ``circa-verify`` gives the plan with these values substituted."""
    plan = api.load_plan(plan_path)
    by_selector = {p.selector: p for p in plan_parameters(plan)}
    for selector, value in assignments.items():
        plan = with_value(plan, by_selector[selector], value)
    return api.verify(plan, engine, evidence=False)


def sweep_json(argv: list[str], tmp_path: Path) -> tuple[int, dict]:
    out = tmp_path / "sweep.json"
    code = main(["sweep", *argv, "--format", "json", "-o", str(out)])
    return code, json.loads(out.read_text()) if out.exists() else {}


def test_every_point_has_the_verdict_and_margin_of_one_by_one_verification(cluster):
    report = api.sweep(PUMA, ["test-time=0,10ms,1s", "wcet(push-emergency-button)=10ms,150ms,10s"],
                       scheduler=cluster)
    assert report.complete and report.total == 9
    assert [p.values for p in report.points] == [(Fraction(t), Fraction(w)) for t in ("0", "1/100", "1")
                                                 for w in ("1/100", "3/20", "10")]
    assert {p.verdict for p in report.points} == {"verified", "violation"}
    for point in report.points:
        alone = one_by_one(PUMA, dict(zip(report.selectors, point.values)))
        assert point.verdict == ("verified" if alone.verified else "violation")
        assert point.margin == (alone.slack.value if alone.verified and alone.slack else None)


def test_the_zone_engine_sweeps_as_it_verifies(cluster):
    report = api.sweep(PUMA, ["min-delay(emergency-failure)=22s,22.15s,22.2s,31s"], "zone", scheduler=cluster)
    for point in report.points:
        alone = one_by_one(PUMA, {"min-delay(emergency-failure)": point.values[0]}, "zone")
        assert point.verdict == ("verified" if alone.verified else "violation")
    assert report.engine == "zone" and report.count("verified") and report.count("violation")


def test_a_value_outside_its_legal_range_is_bad_input_at_that_point_only(cluster):
    report = api.sweep(PUMA, ["wcet(push-emergency-button)=0,10ms"], scheduler=cluster)
    assert [p.verdict for p in report.points] == ["bad input", "verified"]
    assert "wcet(push-emergency-button)" in report.points[0].message and report.complete


def test_alarms_4_violates_up_to_its_closed_form_bound_and_verifies_above_on_the_local_pool(alarms4, tmp_path):
    code, data = sweep_json([str(alarms4), "--vary", "min-delay(alarm-4-missed)=30s..40s/1s", "--workers", "2"],
                            tmp_path)
    bound = alarms_latency_threshold(4)   # (2n - 1) * (n + 1) * r = 35 s
    assert code == 0 and bound == 35
    assert [p["params"] for p in data["points"]] == [{"min-delay(alarm-4-missed)": str(v)} for v in range(30, 41)]
    assert [p["verdict"] for p in data["points"]] == ["violation" if v <= bound else "verified" for v in range(30, 41)]
    assert [p["margin"] for p in data["points"]] == [None] * 6 + ["1", "2", "3", "4", "5"]
    assert data["engine"] == "latency" and data["stats"]["workers"] == 2


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture
def command_line_cluster(tmp_path):
    """``dask scheduler`` and ``dask worker --nworkers 2`` on loopback, as a user starts them."""
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    log = open(tmp_path / "dask.log", "w")
    processes = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                   "--no-dashboard"], env=env, stdout=log, stderr=log, start_new_session=True)]
    try:
        processes.append(subprocess.Popen([str(DASK), "worker", address, "--nworkers", "2", "--nthreads", "1",
                                           "--no-dashboard"], env=env, stdout=log, stderr=log,
                                          start_new_session=True))
        deadline = time.monotonic() + 90
        while True:
            try:
                with Client(address, timeout=10) as client:
                    client.wait_for_workers(2, timeout=60)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield address
    finally:
        for process in reversed(processes):
            os.killpg(process.pid, signal.SIGTERM)
        for process in processes:
            try:
                process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=30)
        log.close()


def test_alarms_4_boundary_through_the_dask_command_line_tools(alarms4, command_line_cluster, tmp_path):
    code, data = sweep_json([str(alarms4), "--vary", "min-delay(alarm-4-missed)=30s..40s/1s",
                             "--scheduler", command_line_cluster], tmp_path)
    assert code == 0 and data["stats"]["workers"] == 2
    assert [p["verdict"] for p in data["points"]] == ["violation"] * 6 + ["verified"] * 5


def _dying_verify(plan, engine, backend, evidence, *, marker: str):
    """Kill the worker process at the first point it is given (once), then verify."""
    if not os.path.exists(marker):
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return api.verify(plan, engine, backend, evidence=evidence)


def _failing_verify(plan, engine, backend, evidence, *, marker: str, always: Fraction | None = None):
    """Raise at the first call (once), and at every point whose test time is ``always``."""
    if plan.schedule.test_time == always:
        raise RuntimeError("this point always fails")
    if not os.path.exists(marker):
        Path(marker).write_text("failed once")
        raise RuntimeError("a passing failure")
    return api.verify(plan, engine, backend, evidence=evidence)


def _study(path: str, vary: list[str]):
    plan = api.load_plan(path)
    return plan, parse_axes(vary, plan)


def test_a_killed_worker_loses_no_point(tmp_path):
    plan, axes = _study(PUMA, ["test-time=0,10ms,20ms,1s"])
    marker = tmp_path / "died"
    report = run_sweep(plan, axes, "latency", "auto", functools.partial(_dying_verify, marker=str(marker)),
                       workers=2)
    assert marker.exists()   # a worker process was killed
    assert report.complete and len(report.points) == 4
    for point in report.points:
        assert point.verdict == ("verified" if one_by_one(PUMA, {"test-time": point.values[0]}).verified
                                 else "violation")


def test_a_point_that_raises_is_retried_once_then_reported_with_its_parameters(cluster, tmp_path):
    plan, axes = _study(PUMA, ["test-time=0,10ms,20ms"])
    verify = functools.partial(_failing_verify, marker=str(tmp_path / "once"), always=Fraction(1, 50))
    report = run_sweep(plan, axes, "latency", "auto", verify, scheduler=cluster)
    assert (tmp_path / "once").exists()
    assert [p.verdict for p in report.points] == ["verified", "verified", "internal error"]
    assert report.points[2].params == {"test-time": "1/50"} and "always fails" in report.points[2].message
    assert not report.complete and len(report.points) == 3


def test_an_interrupted_study_resumes_with_only_the_missing_points(alarms4, cluster, tmp_path):
    store = tmp_path / "study.sqlite"
    vary = ["min-delay(alarm-4-missed)=30s..40s/1s"]

    def interrupt_after_three(report):
        if len(report.points) >= 3:
            raise KeyboardInterrupt

    first = api.sweep(alarms4, vary, scheduler=cluster, store=store, progress=interrupt_after_three)
    assert first.interrupted and 3 <= len(first.points) < 11
    done_first = len(first.points)
    second = api.sweep(alarms4, vary, scheduler=cluster, store=store)
    assert second.complete and second.stats["run"] == 11 - done_first and second.stats["stored"] == done_first
    assert sum(p.stored for p in second.points) == done_first
    assert [p.verdict for p in second.points] == ["violation"] * 6 + ["verified"] * 5
    third = api.sweep(alarms4, vary, scheduler=cluster, store=store)
    assert third.stats["run"] == 0 and [p.verdict for p in third.points] == [p.verdict for p in second.points]


def test_the_store_reports_what_it_holds_as_csv(cluster, tmp_path, capsys):
    store = tmp_path / "study.sqlite"
    assert main(["sweep", PUMA, "--vary", "test-time=0,1s", "--scheduler", cluster, "--store", str(store),
                 "--quiet"]) == 0
    capsys.readouterr()
    assert main(["sweep", "--store", str(store), "--report", "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [(r["test-time"], r["verdict"]) for r in rows] == [("0", "verified"), ("1", "violation")]
    assert rows[0]["plan"] == PUMA and rows[0]["engine"] == "latency" and Fraction(rows[0]["margin"]) == one_by_one(PUMA, {"test-time": Fraction(0)}).slack.value


@pytest.mark.parametrize("vary, expected", [
    ("test-tme=0..1s/1s", "did you mean test-time?"),
    ("wcet(push-emergncy-button)=1s", "did you mean push-emergency-button?"),
    ("test-time=1s..0s/1s", "TO is below FROM"),
    ("test-time=0..1s/0s", "the step must be positive"),
    ("test-time=0..1s", "a range needs a step"),
    ("test-time=fast", "is not a time"),
])
def test_a_bad_vary_is_bad_input_with_a_hint(vary, expected, capsys):
    assert main(["sweep", PUMA, "--vary", vary]) == 2
    err = capsys.readouterr().err
    assert expected in err and "Traceback" not in err


def test_a_worker_evaluates_a_point_from_text_alone(tmp_path):
    plan = api.load_plan(PUMA)
    texts = (Path(plan.domain.path).read_text(), Path(plan.path).read_text())
    job = {"domain": ["elsewhere/puma.circa", texts[0]], "plan": ["elsewhere/puma.yaml", texts[1]],
           "engine": "latency", "backend": "auto", "params": [["test-time", None, "1/100"]]}
    result = evaluate_point(job, api.verify)
    alone = one_by_one(PUMA, {"test-time": Fraction(1, 100)})
    assert result["verdict"] == "verified" and Fraction(result["margin"]) == alone.slack.value


def _svg_texts(path: Path) -> list[str]:
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    return ["".join(node.itertext()) for node in root.iter("{http://www.w3.org/2000/svg}text")]


def test_svg_of_one_parameter_names_axes_verdicts_and_boundary(alarms4, tmp_path):
    picture = tmp_path / "study.svg"
    assert main(["sweep", str(alarms4), "--vary", "min-delay(alarm-4-missed)=33s..38s/1s", "--workers", "1",
                 "--svg", str(picture), "--quiet"]) == 0
    texts = _svg_texts(picture)
    assert "MIN-DELAY of alarm-4-missed (s)" in texts
    assert any(t.startswith("margin") for t in texts)
    assert {"verified", "violation", "verdict boundary"} <= set(texts)


def test_svg_of_two_parameters_is_a_grid_with_margins_in_cells(alarms4, cluster, tmp_path):
    picture = tmp_path / "grid.svg"
    assert main(["sweep", str(alarms4), "--vary", "min-delay(alarm-4-missed)=35s,36s,37s",
                 "--vary", "wcet(answer-1)=500ms,1s", "--scheduler", cluster, "--svg", str(picture), "--quiet"]) == 0
    texts = _svg_texts(picture)
    assert "MIN-DELAY of alarm-4-missed (s)" in texts and "WORST-CASE-EXEC-TIME of answer-1 (s)" in texts
    assert {"35 s", "36 s", "500 ms", "verified", "violation", "verdict boundary"} <= set(texts)
    report = api.sweep(alarms4, ["min-delay(alarm-4-missed)=35s,36s,37s", "wcet(answer-1)=500ms,1s"],
                       scheduler=cluster)
    from circa_verify.language.times import format_time
    for point in report.points:
        if point.margin is not None:
            assert format_time(point.margin) in texts


def test_svg_of_three_parameters_is_refused_before_running(alarms4, capsys):
    assert main(["sweep", str(alarms4), "--vary", "min-delay(alarm-4-missed)=35s", "--vary", "wcet(answer-1)=1s",
                 "--vary", "test-time=0", "--svg", "x.svg"]) == 2
    assert "one or two parameters" in capsys.readouterr().err


def test_a_scheduler_that_does_not_answer_is_bad_input_with_a_hint(monkeypatch, capsys):
    import circa_verify.studies.runner as runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", 2)
    assert main(["sweep", PUMA, "--vary", "test-time=0", "--scheduler", f"tcp://127.0.0.1:{_free_port()}"]) == 2
    err = capsys.readouterr().err
    assert "no Dask scheduler answers there" in err and "dask scheduler" in err and "Traceback" not in err
