"""Regressions found by adversarial QA of the inputs (hostile numbers, files and options).

Absurd numbers are bad input (exit 2, located), never a hang or an
internal error: ``1e99999999`` used to hang Fraction(), and ``1e5000`` to
crash on Python's int-to-text limit (exit 3).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from circa_verify.cli import main

DATA = Path(__file__).parent / "cases"
PLAN = "domain: emergency.circa\ncontroller:\n  - when: {emergency: T}\n    do: push-emergency-button\n"


@pytest.fixture()
def work(tmp_path: Path) -> Path:
    shutil.copy(DATA / "emergency.circa", tmp_path / "emergency.circa")
    return tmp_path


@pytest.mark.parametrize("value", ["1e99999999", "1e5000", "1e-5000", "1e41", "1" * 5000])
def test_absurd_response_bound_is_located_bad_input(work, capsys, value):
    (work / "plan.yaml").write_text(PLAN + f"response:\n  push-emergency-button: {value}\n")
    assert main([str(work / "plan.yaml"), "--no-cert"]) == 2
    err = capsys.readouterr().err
    assert "plan.yaml:6:26: error:" in err and "out of range" in err and "^" in err


@pytest.mark.parametrize("value", ["1e99999999", "1e5000", "1" * 5000])
def test_absurd_domain_delay_is_located_bad_input(work, capsys, value):
    text = (work / "emergency.circa").read_text()
    assert "MIN-DELAY: 30 [seconds]" in text
    (work / "emergency.circa").write_text(text.replace("MIN-DELAY: 30 [seconds]", f"MIN-DELAY: {value}"))
    (work / "plan.yaml").write_text(PLAN)
    assert main([str(work / "plan.yaml"), "--no-cert"]) == 2
    err = capsys.readouterr().err
    assert "emergency.circa:" in err and "error:" in err and "out of range" in err


def test_large_but_sane_times_still_load(work, capsys):
    (work / "plan.yaml").write_text(PLAN + "response:\n  push-emergency-button: 1e40\n")
    assert main([str(work / "plan.yaml"), "--no-cert"]) == 1  # R = 1e40 s misses the 30 s deadline


def test_cert_never_overwrites_the_plan_or_domain(work, capsys):
    plan = work / "plan.yaml"
    plan.write_text(PLAN)
    domain_text = (work / "emergency.circa").read_text()
    assert main([str(plan), "--cert", str(plan)]) == 2
    assert main([str(plan), "--cert", str(work / "emergency.circa")]) == 2
    plan.write_text(PLAN + "certificate: plan.yaml\n")
    assert main([str(plan)]) == 2
    assert "refusing to overwrite the input file" in capsys.readouterr().err
    assert plan.read_text() == PLAN + "certificate: plan.yaml\n"
    assert (work / "emergency.circa").read_text() == domain_text


def test_report_output_never_overwrites_the_domain(work, capsys):
    plan = work / "plan.yaml"
    plan.write_text(PLAN)
    domain_text = (work / "emergency.circa").read_text()
    assert main([str(plan), "--no-cert", "-o", str(work / "emergency.circa")]) == 2
    err = capsys.readouterr().err
    assert "refusing to" in err and "emergency.circa" in err
    assert (work / "emergency.circa").read_text() == domain_text


def test_common_options_may_come_before_the_plan(work, capsys):
    (work / "plan.yaml").write_text(PLAN)
    assert main(["--engine", "zone", "--no-cert", str(work / "plan.yaml")]) == 0
    assert "verified (zone engine)" in capsys.readouterr().out
