"""The public Python API as a user calls it (issue 11, item 3).

Each function is called on the shipped models by path and by loaded object;
its answers are checked against what the command line says for the same
input, since the command line is a thin layer over the API.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from casebook import CASES

import circa_verify as cv
from circa_verify.cli import main
from circa_verify.reports.text import render_verdict

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
PROOFS = ROOT / "proofs"


def _expected(plan: Path, engine: str) -> bool:
    """The verdict a shipped plan promises (the convention of .ci/models.py)."""
    lines = [line.strip() for line in plan.read_text().splitlines()]
    if "# expect: violation" not in lines:
        return True
    return engine == "zone" and "# expect: zone verified" in lines


SHIPPED = sorted(MODELS.glob("*.yaml"))
#: the shipped plans that name a certificate, with the engine it is for
CERTIFIED = [(plan, cv.load_plan(plan)) for plan in SHIPPED if cv.load_plan(plan).certificate]


@pytest.mark.parametrize("engine", ["latency", "zone"])
@pytest.mark.parametrize("plan", SHIPPED, ids=lambda p: p.name)
def test_verify_a_shipped_plan_by_path_and_by_plan(plan, engine):
    by_path = cv.verify(plan, engine=engine)
    by_plan = cv.verify(cv.load_plan(plan), engine=engine)
    assert by_path.verified == by_plan.verified == _expected(plan, engine)
    assert by_path.engine == by_plan.engine == engine
    assert by_path.trace == by_plan.trace
    if by_path.verified:
        assert by_path.trace is None and by_path.certificate is not None
    else:
        # a violation is a result with its counterexample, never an exception
        assert by_path.trace is not None and by_path.trace.steps and by_path.trace.reason.message
        assert by_path.certificate is None


def test_the_done_when_command_of_the_issue():
    command = "import circa_verify as cv; print(cv.verify('models/puma.yaml').verified)"
    result = subprocess.run([sys.executable, "-c", command], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert result.stdout == "True\n"


def test_the_engine_is_the_plans_else_latency():
    assert cv.verify(MODELS / "puma.yaml").engine == "latency"
    zone_plan = cv.load_plan(MODELS / "puma-once-per-loop.yaml")
    assert zone_plan.engine == "zone"
    assert cv.verify(zone_plan).engine == "zone"
    assert cv.verify(replace(zone_plan, engine=None), evidence=False).engine == "latency"


@pytest.mark.parametrize("engine", ["latency", "zone"])
@pytest.mark.parametrize("plan", [MODELS / "puma.yaml", MODELS / "puma-slow.yaml"], ids=lambda p: p.name)
def test_verify_gives_the_verdict_the_command_line_prints(plan, engine, capsys):
    verdict = cv.verify(plan, engine=engine)
    status = main([str(plan), "--engine", engine, "--format", "json", "--no-cert"])
    printed = json.loads(capsys.readouterr().out)
    assert status == (0 if verdict.verified else 1)
    mine = json.loads(render_verdict(verdict.plan, verdict, "json"))
    for data in (mine, printed):
        data["stats"].pop("seconds")
        data["stats"].pop("bdd_nodes", None)
    assert mine == printed


@pytest.mark.parametrize("path,plan", CERTIFIED, ids=lambda p: getattr(p, "name", ""))
def test_the_certificate_is_the_one_the_command_line_writes(path, plan):
    verdict = cv.verify(path)
    shipped = (path.parent / plan.certificate).resolve()
    assert cv.certificate_text(verdict.certificate).encode() == shipped.read_bytes()


def test_a_certificate_is_written_only_when_asked(tmp_path, capsys):
    before = sorted(PROOFS.iterdir())
    verdict = cv.verify(MODELS / "puma.yaml")
    assert sorted(PROOFS.iterdir()) == before and not list(tmp_path.iterdir())
    mine = tmp_path / "api.cert.json"
    theirs = tmp_path / "cli.cert.json"
    cv.verify(MODELS / "puma.yaml", certificate=mine)
    assert main([str(MODELS / "puma.yaml"), "--cert", str(theirs)]) == 0
    assert mine.read_bytes().replace(b"api.cert", b"") == theirs.read_bytes().replace(b"cli.cert", b"")
    cv.write_certificate(verdict, tmp_path / "again.cert.json")
    assert (tmp_path / "again.cert.json").read_bytes() == mine.read_bytes()
    assert cv.check_certificate(mine).valid


def test_bad_input_raises_a_located_input_error():
    with pytest.raises(cv.InputError) as caught:
        cv.verify(CASES / "bad-name.yaml")
    error = caught.value
    assert isinstance(error, cv.CircaError) and isinstance(error, ValueError)
    assert str(error.location) == f"{CASES / 'bad-name.yaml'}:3:12"
    assert "did you mean emergency?" in error.message
    assert str(error).startswith(f"{error.location}: error: ")
    with pytest.raises(cv.InputError, match="no such plan file"):
        cv.load_plan(CASES / "nowhere.yaml")
    with pytest.raises(cv.InputError) as domain_error:
        cv.load_domain(MODELS / "puma.yaml")
    assert domain_error.value.location is not None and domain_error.value.location.line >= 1


def test_unknown_engine_and_backend_names_list_the_choices():
    with pytest.raises(cv.InputError) as engine:
        cv.verify(MODELS / "puma.yaml", engine="quantum")
    assert "latency" in str(engine.value) and "zone" in str(engine.value)
    with pytest.raises(cv.InputError, match="did you mean zone"):
        cv.verify(MODELS / "puma.yaml", engine="zon")
    with pytest.raises(cv.InputError) as backend:
        cv.verify(MODELS / "puma.yaml", backend="cuda")
    assert "cudd" in str(backend.value)
    with pytest.raises(cv.InputError, match="tchecker"):
        cv.export(MODELS / "puma.yaml", "nusmv")


def test_a_plan_without_a_controller_is_synthesized_first(tmp_path):
    for name in ("emergency.circa",):
        (tmp_path / name).write_text((CASES / name).read_text())
    (tmp_path / "open.yaml").write_text("domain: emergency.circa\n")
    verdict = cv.verify(tmp_path / "open.yaml")
    assert verdict.verified and verdict.synthesis is not None and verdict.synthesis.found
    assert verdict.plan.rules and verdict.plan.path == str(tmp_path / "open.yaml")
    assert "synthesized" in verdict.certificate      # the certificate carries the controller it proves
    (tmp_path / "tight.circa").write_text((CASES / "emergency.circa").read_text()
                                          .replace("30 [seconds]", "1 [seconds]"))
    (tmp_path / "hopeless.yaml").write_text("domain: tight.circa\n")
    hopeless = cv.verify(tmp_path / "hopeless.yaml")
    assert not hopeless.verified and hopeless.trace is None
    assert hopeless.synthesis is not None and not hopeless.synthesis.found and hopeless.synthesis.why


def test_synthesize_by_path_domain_and_plan():
    by_path = cv.synthesize(MODELS / "puma.circa")
    by_domain = cv.synthesize(cv.load_domain(MODELS / "puma.circa"))
    assert by_path.found and by_domain.found
    assert by_path.plan.rules == by_domain.plan.rules
    assert cv.verify(by_path).verified
    plan = cv.load_plan(MODELS / "puma.yaml")
    for_plan = cv.synthesize(plan)
    assert for_plan.plan.path == plan.path and for_plan.plan.certificate == plan.certificate
    assert for_plan.plan.schedule.test_time == plan.schedule.test_time


def test_compile_taps_on_a_shipped_plan():
    report = cv.compile_taps(MODELS / "puma.yaml")
    assert isinstance(report, cv.TapReport) and report.schedulable
    assert len(report.taps) == len(cv.load_plan(MODELS / "puma.yaml").rules)
    assert cv.verify(report.compiled).verified
    with pytest.raises(cv.InputError, match="no controller to compile"):
        cv.compile_taps(replace(cv.load_plan(MODELS / "puma.yaml"), rules=None))


def test_simulate_and_replay_on_shipped_plans(tmp_path):
    report = cv.simulate(MODELS / "puma.yaml", runs=30, seed=2)
    assert isinstance(report, cv.SimulationReport) and report.runs == 30 and report.failures == 0
    assert cv.simulate(cv.load_plan(MODELS / "puma.yaml"), runs=30, seed=2) == report
    violation = cv.verify(MODELS / "puma-slow.yaml", engine="zone")
    replayed = cv.simulate(MODELS / "puma-slow.yaml", replay=violation.trace)
    assert replayed.failed and all(check.ok for check in replayed.replay)
    trace_file = tmp_path / "trace.json"
    assert main([str(MODELS / "puma-slow.yaml"), "--engine", "zone", "--format", "json", "-o", str(trace_file)]) == 1
    assert cv.simulate(MODELS / "puma-slow.yaml", replay=trace_file).failed


def test_export_both_formats_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    uppaal = cv.export(MODELS / "puma.yaml", "uppaal")
    assert uppaal.model.startswith("<?xml") and "A[]" in uppaal.query
    tchecker = cv.export(cv.load_plan(MODELS / "puma.yaml"), "tchecker")
    assert tchecker.query is None and "process:" in tchecker.model
    assert not list(tmp_path.iterdir())
    assert main(["export", str(MODELS / "puma.yaml"), "--to", "tchecker", "-o", "out.ta"]) == 0
    assert (tmp_path / "out.ta").read_text() == tchecker.model


@pytest.mark.parametrize("certificate", sorted(PROOFS.glob("*.cert.json")), ids=lambda p: p.name)
def test_check_every_shipped_certificate(certificate):
    check = cv.check_certificate(certificate)
    assert (check.kind, check.valid) == ("certificate", True), check.message
    data = json.loads(certificate.read_text())
    assert cv.check_certificate(data, base=certificate.parent) == replace(check, path="<data>")


def test_check_a_stale_certificate_and_a_zone_counterexample(tmp_path):
    stale = json.loads((PROOFS / "puma.cert.json").read_text())
    stale["files"]["plan"]["sha256"] = "0" * 64
    assert not cv.check_certificate(stale, base=PROOFS).valid
    trace_file = tmp_path / "trace.json"
    assert main([str(MODELS / "puma-slow.yaml"), "--engine", "zone", "--format", "json", "-o", str(trace_file)]) == 1
    check = cv.check_certificate(trace_file, plan=MODELS / "puma-slow.yaml")
    assert (check.kind, check.valid) == ("counterexample", True)
    with pytest.raises(cv.InputError) as not_json:
        cv.check_certificate(MODELS / "puma.circa")
    assert not_json.value.location is not None


def test_the_public_names_are_all_importable():
    for name in cv.__all__:
        assert getattr(cv, name) is not None, name
    for name in ("verify", "load_domain", "load_plan", "synthesize", "compile_taps", "simulate", "export",
                 "check_certificate", "Verdict", "Trace", "Plan", "Domain", "InputError", "CircaError"):
        assert name in cv.__all__
    assert cv.ENGINES == ("latency", "zone", "exact")
