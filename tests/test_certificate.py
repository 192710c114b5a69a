"""Certificates: written byte-identically, accepted by the separate checker,
and rejected, naming the first failing condition, once anything they rest on
is changed: the domain file, the plan file, a lowered or raised ``L_min``, a
removed arc, a missing node."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from circa_verify.certify.certificate import write_certificate
from circa_verify.certify.checker import check_certificate
from circa_verify.cli import main
from circa_verify.latency.engine import verify_latency
from circa_verify.language.families import write_member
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
    assert data["engine"] == "latency" and data["format"] == "circa-verify certificate 2"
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


def lower_the_first_lmin(data):
    data["evidence"]["bounds"][0]["lmin"] = "29999/1000"


def raise_every_lmin(data):
    for bound in data["evidence"]["bounds"]:
        bound["lmin"] = "11"


def drop_the_first_arc(data):
    data["evidence"]["arcs"].pop(0)


def remove_a_node(data):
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


def move_the_initial_node(data):
    for node in data["evidence"]["nodes"]:
        if node["initial"]:
            node["cubes"] = [{"emergency": ["nil"], "part-in-gripper": ["T"]}]
            node["initial"] = False  # it holds no initial state now


def misstate_a_response_bound(data):
    data["response_bounds"][0]["R"] = "3"


#: (case, coarse, edit of the certificate, phrases the checker's message names)
EDITED_EVIDENCE = [
    pytest.param("emergency-tight", True, lower_the_first_lmin,
                 ("L_min(emergency-failure) at node 0 is 29999/1000", "definition over the stated arcs gives 30"),
                 id="lowered-lmin-is-not-its-definition"),
    pytest.param("ghost-benign", False, raise_every_lmin, ("above dmin(burn-out)",),
                 id="raised-lmin-exceeds-its-definition"),
    pytest.param("ghost-benign", True, drop_the_first_arc, ("is not stated",), id="removed-arc-is-detected"),
    pytest.param("emergency", True, remove_a_node, ("in no node",), id="missing-node-is-detected"),
    pytest.param("emergency", True, move_the_initial_node, ("initial state emergency=nil, part-in-gripper=nil",),
                 id="missing-initial-node-is-detected"),
    pytest.param("emergency", True, misstate_a_response_bound, ("response bound of rule 0",),
                 id="stated-response-bound-must-match-the-loop"),
]


@pytest.mark.parametrize("case,coarse,change,phrases", EDITED_EVIDENCE)
def test_edited_evidence_is_rejected(work, case, coarse, change, phrases):
    path = certify(work, case, coarse=coarse)
    edit(path, change)
    result = check_certificate(str(path))
    assert not result.ok and all(phrase in result.message for phrase in phrases), result.message


def write_alarms(work: Path, n: int, deadline: int) -> Path:
    """The alarms family member of size ``n`` (circa_verify.language.families), written into ``work``."""
    return write_member(work, "alarms", n, deadline)[1]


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
