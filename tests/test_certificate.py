"""Certificates: written byte-identically, accepted by the separate checker,
and rejected, naming the first failing condition, once anything they rest on
is changed: the domain file, the plan file, a lowered or raised ``L_min``, a
removed arc, a missing node."""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
from pathlib import Path

import pytest

from circa_verify.certify.certificate import write_certificate
from circa_verify.certify.checker import check_certificate
from circa_verify.cli import main
from circa_verify.latency.engine import verify_latency
from circa_verify.language.plan import load_plan
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.results import Verdict

from casebook import LATENCY, stem, verified_by

#: the plans the latency engine verifies (tests/cases/expected.yaml); the
#: ``work`` fixture (conftest.py) copies every case into a fresh folder
VERIFIED = [stem(name) for name in verified_by(LATENCY)]


def certify(work: Path, case: str, *, coarse: bool = True) -> Path:
    plan = load_plan(str(work / f"{case}.yaml"))
    verdict = verify_latency(plan, evidence=True, coarse=coarse)
    assert verdict.verified
    path = work / "proofs" / f"{case}.cert.json"
    write_certificate(plan, verdict, path)
    return path


def edit(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("coarse", [True, False])
@pytest.mark.parametrize("case", VERIFIED)
def test_certificates_check_and_are_byte_identical(work, case, coarse):
    path = certify(work, case, coarse=coarse)
    first = path.read_bytes()
    certify(work, case, coarse=coarse)
    assert path.read_bytes() == first
    result = check_certificate(str(path))
    assert result.ok, result.message
    data = json.loads(first)
    assert data["files"]["plan"]["path"] == f"../{case}.yaml"
    assert data["files"]["domain"]["sha256"] == hashlib.sha256((work / data["files"]["domain"]["path"].replace("../", "")).read_bytes()).hexdigest()
    assert data["engine"] == "latency" and data["format"] == "circa-verify certificate 1"
    assert "seconds" not in first.decode()


def test_explicit_finest_graph_is_a_valid_certificate(work):
    plan = load_plan(str(work / "ghost-benign.yaml"))
    path = work / "finest.cert.json"
    write_certificate(plan, Verdict("latency", True, None, {}, explicit_plan_graph(plan)), path)
    assert check_certificate(str(path)).ok


def test_preemption_inequalities_are_exact_strings(work):
    data = json.loads(certify(work, "emergency-tight").read_text())
    bound = data["evidence"]["bounds"][0]
    assert bound["inequality"] == "D_max = 29999/1000 < L_min = 30"
    assert data["response_bounds"][0]["R"] == "29999/1000"


def test_changed_domain_file_is_stale(work):
    path = certify(work, "emergency")
    with open(work / "emergency.circa", "a") as handle:
        handle.write("\n;; an edit\n")
    result = check_certificate(str(path))
    assert not result.ok and "stale" in result.message and "domain" in result.message


def test_changed_plan_file_is_stale(work):
    path = certify(work, "emergency")
    text = (work / "emergency.yaml").read_text().replace("push-emergency-button", "push-emergency-button ")
    (work / "emergency.yaml").write_text(text + "\n")
    result = check_certificate(str(path))
    assert not result.ok and "plan" in result.message


def test_lowered_lmin_breaks_its_preemption_inequality(work):
    path = certify(work, "emergency-tight")

    def lower(data):
        data["evidence"]["bounds"][0]["lmin"] = "29999/1000"

    edit(path, lower)
    result = check_certificate(str(path))
    assert not result.ok and "preemption of emergency-failure" in result.message and "is not <" in result.message


def test_raised_lmin_exceeds_its_definition(work):
    path = certify(work, "ghost-benign", coarse=False)

    def raise_it(data):
        for bound in data["evidence"]["bounds"]:
            bound["lmin"] = "11"

    edit(path, raise_it)
    result = check_certificate(str(path))
    assert not result.ok and "above dmin(burn-out)" in result.message


def write_alarms(work: Path, n: int, deadline: int) -> Path:
    sys.path.insert(0, str(Path(__file__).parent.parent / "benchmarks"))
    from alarms import alarms_text

    (work / "alarms.circa").write_text(alarms_text(n, deadline))
    lines = ["domain: alarms.circa", "controller:"]
    for k in range(1, n + 1):
        tests = ", ".join([f"alarm-{j}: {{not: on}}" for j in range(1, k)] + [f"alarm-{k}: on"])
        lines += [f"  - when: {{{tests}}}", f"    do: answer-{k}"]
    (work / "alarms.yaml").write_text("\n".join(lines) + "\n")
    return work / "alarms.yaml"


def test_lmin_that_ignores_an_enabling_predecessor_is_rejected(work):
    plan = load_plan(str(write_alarms(work, 2, 10)))
    verdict = verify_latency(plan, evidence=True)
    assert verdict.verified and verdict.stats["refinements"] >= 1
    path = work / "alarms.cert.json"
    write_certificate(plan, verdict, path)
    assert check_certificate(str(path)).ok
    data = json.loads(path.read_text())
    evidence = data["evidence"]
    low = [b for b in evidence["bounds"] if b["lmin"] != "10"]
    assert low, "some L_min is lowered by an enabling predecessor"
    low[0]["lmin"] = "10"
    path.write_text(json.dumps(data))
    result = check_certificate(str(path))
    assert not result.ok and "allows at most" in result.message


def test_removed_arc_is_detected(work):
    path = certify(work, "ghost-benign")

    def drop(data):
        data["evidence"]["arcs"].pop(0)

    edit(path, drop)
    result = check_certificate(str(path))
    assert not result.ok and "is not stated" in result.message


def test_missing_node_is_detected(work):
    path = certify(work, "emergency")

    def remove(data):
        evidence = data["evidence"]
        gone = next(n["id"] for n in evidence["nodes"] if not n["initial"])
        evidence["nodes"] = [n for n in evidence["nodes"] if n["id"] != gone]
        for k, node in enumerate(evidence["nodes"]):
            old = node["id"]
            node["id"] = k
            for a in evidence["arcs"]:
                for end in ("source", "target"):
                    if a[end] == old:
                        a[end] = -1 - k
        evidence["arcs"] = [a for a in evidence["arcs"] if a["source"] != gone and a["target"] != gone]
        for a in evidence["arcs"]:
            a["source"], a["target"] = -1 - a["source"], -1 - a["target"]
        evidence["bounds"] = [b for b in evidence["bounds"] if b["node"] != gone]

    edit(path, remove)
    result = check_certificate(str(path))
    assert not result.ok and "in no node" in result.message


def test_missing_initial_node_is_detected(work):
    path = certify(work, "emergency")

    def remove(data):
        for node in data["evidence"]["nodes"]:
            if node["initial"]:
                node["cubes"] = [{"emergency": ["nil"], "part-in-gripper": ["T"]}]

    edit(path, remove)
    result = check_certificate(str(path))
    assert not result.ok and "initial state emergency=nil, part-in-gripper=nil" in result.message


def test_stated_response_bound_must_match_the_loop(work):
    path = certify(work, "emergency")

    def change(data):
        data["response_bounds"][0]["R"] = "3"

    edit(path, change)
    result = check_certificate(str(path))
    assert not result.ok and "response bound of rule 0" in result.message


def test_check_command_exit_codes(work, capsys):
    path = certify(work, "emergency")
    assert main(["check", str(path)]) == 0
    assert "valid" in capsys.readouterr().out
    with open(work / "emergency.circa", "a") as handle:
        handle.write(";; edit\n")
    assert main(["check", str(path)]) == 1
    assert "INVALID" in capsys.readouterr().out
    (work / "garbage.json").write_text("{ not json")
    assert main(["check", str(work / "garbage.json")]) == 2


def test_zone_certificates_go_to_the_zone_checker(work):
    """A latency proof relabelled as a zone proof is judged by the zone
    checker (SEMANTICS.md section 5, zone engine), which finds no invariant."""
    path = certify(work, "emergency")
    edit(path, lambda data: data.update(engine="zone"))
    result = check_certificate(str(path))
    assert not result.ok
    assert result.message.startswith("the evidence is not a zone invariant")


def test_violations_have_no_certificate(work):
    plan = load_plan(str(work / "ghost.yaml"))
    verdict = verify_latency(plan, evidence=True)
    with pytest.raises(ValueError, match="only a verified plan"):
        write_certificate(plan, verdict, work / "ghost.cert.json")
