"""The zone engine through the command line, as a user meets it: every
conformance case with ``--engine zone`` (exit 0 verified, 1 violation), a
zone certificate written and re-checked, tampering caught, and both
exports written."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from circa_verify.cli import main

from casebook import ZONE as EXPECTED  # plan -> the zone verdict of tests/cases/expected.yaml

# ``work`` (conftest.py): a fresh folder with every case of tests/cases


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_zone_engine_exit_status(work, name, capsys):
    wanted = 0 if EXPECTED[name] == "verified" else 1
    assert main([str(work / name), "--engine", "zone"]) == wanted
    out = capsys.readouterr().out
    if wanted:
        assert "after " in out  # exact delays are printed before each step


def test_zone_certificate_round_trip_and_tampering(work, capsys):
    cert = work / "iru-margin.cert.json"
    assert main([str(work / "iru-margin.yaml"), "--engine", "zone", "--cert", str(cert)]) == 0
    first = cert.read_bytes()
    assert main([str(work / "iru-margin.yaml"), "--engine", "zone", "--cert", str(cert)]) == 0
    assert cert.read_bytes() == first, "certificates must be byte-identical across runs"
    assert main(["check", str(cert)]) == 0
    data = json.loads(cert.read_text())
    assert data["engine"] == "zone" and data["evidence"]["symbolic_states"]
    data["evidence"]["symbolic_states"].pop()
    cert.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["check", str(cert)]) == 1
    assert "INVALID" in capsys.readouterr().out
    # the response bounds a zone proof states are checked against the plan too
    assert main([str(work / "iru-margin.yaml"), "--engine", "zone", "--cert", str(cert)]) == 0
    data = json.loads(cert.read_text())
    data["response_bounds"][0]["R"] = "40"
    cert.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["check", str(cert)]) == 1
    assert "response bound of rule 0: the certificate says 40" in capsys.readouterr().out


def test_exports_are_written(work):
    target = work / "out.tck"
    assert main(["export", str(work / "handover-one-rule.yaml"), "--to", "tchecker", "-o", str(target)]) == 0
    assert target.read_text().startswith("#") and "system:" in target.read_text()
    xml_target = work / "out.xml"
    assert main(["export", str(work / "handover-one-rule.yaml"), "--to", "uppaal", "-o", str(xml_target)]) == 0
    assert "<nta>" in xml_target.read_text()
    assert (work / "out.q").read_text().strip().endswith(")")


def test_long_zone_searches_report_progress(tmp_path):
    from circa_verify.language.families import alarms, write_family
    from circa_verify.language.plan import load_plan
    from circa_verify.zones.engine import verify_zone

    domain_text, plan_text = alarms(7, 105)  # the smallest deadline that verifies: 5,000+ zones
    _, plan_path = write_family(tmp_path, "alarms-7", domain_text, plan_text)
    plan = load_plan(str(plan_path))
    seen = []
    verdict = verify_zone(plan, progress=lambda explored, waiting: seen.append((explored, waiting)))
    assert verdict.stats["zones explored"] >= 2000, verdict.stats
    # a report once at least 2,000 more zones were explored (the search expands them in chunks)
    explored = [e for e, _ in seen]
    assert explored and explored[0] >= 2000 and explored[-1] <= verdict.stats["zones explored"]
    assert all(later - earlier >= 2000 for earlier, later in zip(explored, explored[1:]))
