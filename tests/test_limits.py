"""Limits (issue 12, items 2 and 3; INTERFACE.md section 3).

Bad input is exit 2 however large it is: a file over its size limit or not
a regular file (``/dev/zero``) is refused before it is read whole; a number
with thousands of digits or a nesting thousands deep is a located error, not
Python's int-conversion ``ValueError`` or a ``RecursionError`` (exit 3). A
search that passes ``--max-memory`` or ``--timeout`` exits 4, says which
limit, how far it got and what might answer instead, and gives no verdict;
``simulate`` refuses work it cannot finish.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import circa_verify as cv
from circa_verify.cli import main
from circa_verify.language.limits import MAX_CERTIFICATE_BYTES, MAX_TEXT_BYTES

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models"
PROOFS = ROOT / "proofs"


def run_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """The command in a process of its own (a hang fails the test instead of stalling it)."""
    return subprocess.run([sys.executable, "-m", "circa_verify", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


@pytest.fixture()
def puma(tmp_path: Path) -> Path:
    for name in ("puma.circa", "puma.yaml"):
        shutil.copy(MODELS / name, tmp_path / name)
    return tmp_path


def wide_plan(folder: Path, features: int = 200) -> Path:
    """A plan over ``features`` boolean features with no INITIAL: 2**features
    initial states, which the latency engine verifies symbolically at once."""
    declared = "\n".join(f"  f{k}: T nil" for k in range(features))
    (folder / "wide.circa").write_text(
        f"FEATURES\n  alarm: T nil\n{declared}\n\n"
        "EVENT ring\n  PRECONDS: ((alarm nil))\n  POSTCONDS: ((alarm T))\n\n"
        "TEMPORAL burn\n  PRECONDS: ((alarm T))\n  POSTCONDS: ((failure T))\n  MIN-DELAY: 30 [seconds]\n\n"
        "ACTION answer\n  PRECONDS: ((alarm T))\n  POSTCONDS: ((alarm nil))\n  WORST-CASE-EXEC-TIME: 1 [seconds]\n")
    plan = folder / "wide.yaml"
    plan.write_text("domain: wide.circa\ncontroller:\n  - when: {alarm: T}\n    do: answer\n"
                    "schedule:\n  test-time: 10ms\n")
    return plan


# -- files: size, kind ------------------------------------------------------------

def test_lint_of_a_link_to_dev_zero_is_bad_input_at_once(tmp_path):
    (tmp_path / "zero.circa").symlink_to("/dev/zero")
    done = run_cli("lint", str(tmp_path / "zero.circa"), timeout=60)
    assert done.returncode == 2, done.stderr
    assert "zero.circa is not a regular file" in done.stderr and "Traceback" not in done.stderr


def test_a_certificate_naming_dev_zero_as_its_domain_is_invalid_at_once(tmp_path):
    data = json.loads((PROOFS / "puma.cert.json").read_text())
    data["files"]["domain"]["path"] = "/dev/zero"
    (tmp_path / "c.cert.json").write_text(json.dumps(data))
    done = run_cli("check", str(tmp_path / "c.cert.json"), timeout=60)
    assert done.returncode == 1, done.stderr
    assert "INVALID: the domain file /dev/zero cannot be read" in done.stdout and "not a regular file" in done.stdout


def test_a_domain_over_the_size_limit_is_refused_with_its_size_and_the_limit(puma, capsys):
    domain = puma / "puma.circa"
    text = domain.read_text()
    with domain.open("a") as handle:
        handle.write((";;" + "x" * 1000 + "\n") * (MAX_TEXT_BYTES // 1000 + 10))
    assert domain.stat().st_size > MAX_TEXT_BYTES > len(text)
    assert main(["lint", str(domain)]) == 2
    err = capsys.readouterr().err
    assert "puma.circa is too large for a domain file" in err and "the limit is 16 MiB" in err
    assert main([str(puma / "puma.yaml"), "--no-cert"]) == 2
    assert "too large for a domain file" in capsys.readouterr().err


def test_a_certificate_may_be_larger_than_a_domain(tmp_path, capsys):
    """Certificates grow with the model: one over the domain limit is still read (and checked)."""
    data = json.loads((PROOFS / "puma.cert.json").read_text())
    data["padding"] = "x" * (MAX_TEXT_BYTES + 1000)
    (tmp_path / "big.cert.json").write_text(json.dumps(data))
    assert MAX_CERTIFICATE_BYTES > (tmp_path / "big.cert.json").stat().st_size > MAX_TEXT_BYTES
    assert main(["check", str(tmp_path / "big.cert.json")]) in (0, 1)
    assert "too large" not in capsys.readouterr().err


# -- numbers and nesting -----------------------------------------------------------

def test_a_5000_digit_loop_index_is_a_located_error(puma, capsys):
    plan = puma / "puma.yaml"
    plan.write_text(plan.read_text().replace("loop: [0, 1, 2, 3, 0, 1, 2, 4]", "loop: [0, 1, 2, 3, 0, 1, 2, " + "4" * 5000 + "]"))
    assert main([str(plan), "--no-cert"]) == 2
    err = capsys.readouterr().err
    assert re.search(r"puma\.yaml:\d+:\d+: error: a loop entry of 5000 digits is out of range", err), err
    assert "internal error" not in err


def test_a_5000_digit_integer_in_a_certificate_is_bad_input(tmp_path, capsys):
    text = (PROOFS / "puma.cert.json").read_text()
    huge, count = re.subn(r'("step": |: )(\d+)([,\n])', lambda m: m.group(1) + "7" * 5000 + m.group(3), text, count=1)
    assert count == 1
    (tmp_path / "c.cert.json").write_text(huge)
    assert main(["check", str(tmp_path / "c.cert.json")]) == 2
    err = capsys.readouterr().err
    assert "an integer of 5000 digits (at most 100) is out of range for a certificate" in err
    assert "internal error" not in err


def test_a_certificate_nested_100000_deep_is_bad_input(tmp_path, capsys):
    (tmp_path / "deep.cert.json").write_text("[" * 100_000 + "]" * 100_000)
    assert main(["check", str(tmp_path / "deep.cert.json")]) == 2
    err = capsys.readouterr().err
    assert "nested more than 100 levels deep" in err and "internal error" not in err


@pytest.mark.parametrize("body", ['{"steps": [], "n": ' + "9" * 5000 + "}",
                                  "[" * 100_000 + "]" * 100_000,
                                  '{"steps": ' + "[" * 150 + "]" * 150 + "}"])
def test_a_replayed_trace_with_a_huge_integer_or_nesting_is_bad_input(tmp_path, capsys, body):
    (tmp_path / "t.json").write_text(body)
    assert main(["simulate", str(MODELS / "puma.yaml"), "--replay", str(tmp_path / "t.json")]) == 2
    err = capsys.readouterr().err
    assert ("5000 digits" in err or "nested more than 100 levels" in err) and "internal error" not in err


def test_a_plan_nested_past_the_limit_is_a_located_error(puma, capsys):
    plan = puma / "puma.yaml"
    plan.write_text(plan.read_text() + "response: " + "[" * 150 + "]" * 150 + "\n")
    assert main(["lint", str(plan)]) == 2
    err = capsys.readouterr().err
    assert re.search(r"puma\.yaml:\d+:\d+: error: the YAML is nested too deeply \(more than 100 levels\)", err), err


# -- --max-memory and --timeout ----------------------------------------------------

def test_zone_search_over_2_to_the_200_initial_states_stops_at_the_memory_limit(tmp_path):
    plan = wide_plan(tmp_path)
    done = run_cli(str(plan), "--engine", "zone", "--max-memory", "250M", timeout=300)
    assert done.returncode == 4, done.stderr
    assert "stopped at the memory limit (--max-memory)" in done.stderr and "the limit is 250 MiB" in done.stderr
    assert re.search(r"[\d,]+ initial states enumerated", done.stderr)
    assert "--engine latency" in done.stderr
    assert "verified" not in done.stdout and "violation" not in done.stdout.lower()


def test_the_latency_engine_answers_that_plan(tmp_path, capsys):
    assert main([str(wide_plan(tmp_path)), "--no-cert"]) == 0
    assert "verified" in capsys.readouterr().out


def test_the_per_state_export_of_that_plan_stops_at_the_timeout_and_writes_nothing(tmp_path, capsys):
    plan = wide_plan(tmp_path)
    assert main(["export", str(plan), "--to", "uppaal", "--encoding", "states", "-o", str(tmp_path / "w.xml"),
                 "--timeout", "1"]) == 4
    err = capsys.readouterr().err
    assert "stopped at the time limit (--timeout): the timeout is 1 s" in err
    assert "initial states enumerated" in err and "--engine latency" in err
    assert not (tmp_path / "w.xml").exists() and not (tmp_path / "w.q").exists()


def test_the_symbolic_export_of_that_plan_enumerates_nothing_and_is_written(tmp_path, capsys):
    plan = wide_plan(tmp_path)
    assert main(["export", str(plan), "--to", "uppaal", "-o", str(tmp_path / "w.xml"), "--timeout", "5"]) == 0
    assert "model written to" in capsys.readouterr().err
    assert (tmp_path / "w.xml").stat().st_size < 200_000 and (tmp_path / "w.q").exists()


@pytest.mark.parametrize("command, polled", [
    (["{puma}/puma.yaml", "--no-cert"], "latency engine"),
    (["{puma}/puma.yaml", "--engine", "zone", "--no-cert"], "initial states enumerated"),
    (["synth", "{puma}/puma.circa", "-o", "{puma}/out.yaml"], "planner decisions"),
    (["taps", "{puma}/puma.yaml"], "latency engine"),
    (["check", str(PROOFS / "puma.cert.json")], "initial states enumerated"),
    (["simulate", "{puma}/puma.yaml"], "0 of 1,000 runs completed, no failure seen"),
])
def test_every_search_honours_the_timeout(puma, capsys, command, polled):
    assert main([word.format(puma=puma) for word in command] + ["--timeout", "1us"]) == 4
    captured = capsys.readouterr()
    assert "stopped at the time limit (--timeout)" in captured.err and polled in captured.err
    assert "no verdict" in captured.err and "hint:" in captured.err
    assert "verified" not in captured.out and not (puma / "out.yaml").exists()


@pytest.mark.parametrize("fmt", ["json", "sarif", "junit"])
def test_reports_say_the_run_stopped_at_a_limit(puma, capsys, fmt):
    assert main([str(puma / "puma.yaml"), "--engine", "zone", "--timeout", "1us", "--format", fmt]) == 4
    out = capsys.readouterr().out
    if fmt == "json":
        data = json.loads(out)
        assert data["verdict"] == "stopped at a resource limit" and data["limit"] == "time"
        assert "initial states enumerated" in data["progress"] and "--engine latency" in data["instead"]
    elif fmt == "sarif":
        run = json.loads(out)["runs"][0]
        assert [r["ruleId"] for r in run["results"]] == ["circa/resource-limit"]
        assert run["invocations"][0]["executionSuccessful"] is False
    else:
        assert 'errors="1"' in out and 'type="resource-limit"' in out and "stopped at the time limit" in out


def test_a_plan_that_stops_does_not_stop_the_next_one(tmp_path, capsys):
    plan = wide_plan(tmp_path)
    assert main([str(plan), str(MODELS / "puma.yaml"), "--engine", "zone", "--timeout", "2", "--no-cert"]) == 4
    captured = capsys.readouterr()
    assert "wide.yaml: stopped at the time limit" in captured.err
    assert "puma.yaml: verified (zone engine)" in captured.out


def test_a_memory_error_is_exit_4_not_an_internal_error(monkeypatch, capsys):
    def exhausted(*args, **kwargs):
        raise MemoryError()

    monkeypatch.setattr(cv.api, "verify", exhausted)
    assert main([str(MODELS / "puma.yaml"), "--no-cert"]) == 4
    err = capsys.readouterr().err
    assert "stopped at the memory limit" in err and "internal error" not in err


@pytest.mark.parametrize("option, value, said", [("--max-memory", "lots", "not a memory size"),
                                                 ("--max-memory", "0", "must be positive"),
                                                 ("--timeout", "soon", "is not a time"),
                                                 ("--timeout", "0", "must be positive")])
def test_bad_limits_are_bad_input(capsys, option, value, said):
    assert main([str(MODELS / "puma.yaml"), "--no-cert", option, value]) == 2
    assert said in capsys.readouterr().err


def test_the_api_takes_the_limits(tmp_path):
    with pytest.raises(cv.ResourceLimitReached) as stopped:
        cv.verify(wide_plan(tmp_path), engine="zone", timeout=0.5)
    assert stopped.value.limit == "time" and "initial states enumerated" in stopped.value.progress
    assert "--engine latency" in stopped.value.instead
    with pytest.raises(cv.ResourceLimitReached) as stopped:
        cv.simulate(MODELS / "puma.yaml", runs=10, max_memory=1)
    assert stopped.value.limit == "memory" and "0 of 10 runs completed" in stopped.value.progress
    assert cv.verify(MODELS / "puma.yaml", timeout=600, max_memory=1 << 40).verified


# -- simulate: no work that cannot finish --------------------------------------------

def test_simulate_refuses_an_absurd_number_of_runs(capsys):
    assert main(["simulate", str(MODELS / "puma.yaml"), "--runs", str(10**20)]) == 2
    assert "is more than simulate does in one command (at most 1,000,000)" in capsys.readouterr().err


def test_simulate_refuses_an_absurd_horizon(capsys):
    assert main(["simulate", str(MODELS / "puma.yaml"), "--horizon", "1e30s"]) == 2
    err = capsys.readouterr().err
    assert "turns of the TAP loop (one turn takes 11.08 s" in err and "100,000,000 turns" in err


def test_simulate_stops_at_the_timeout_with_the_runs_it_completed(capsys):
    assert main(["simulate", str(MODELS / "puma.yaml"), "--runs", "1000000", "--timeout", "1"]) == 4
    err = capsys.readouterr().err
    assert re.search(r"[\d,]+ of 1,000,000 runs completed, no failure seen; no verdict", err), err
