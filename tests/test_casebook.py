"""The shared cases themselves: each model once, the table complete and in
step with the specification's conformance table.

``tests/cases/expected.yaml`` restates ``../shared/spec/conformance/
expected.json`` for the conformance cases (the suite needs nothing outside
the checkout); where that folder is present, the two must agree and the case
files must be the specification's, byte for byte.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

from casebook import CASES, ERRORS, EXPECTED, LATENCY, MODELS, SHIPPED, SIMULATOR, TABLE, WHY, ZONE, column

SPEC_CASES = CASES.parent.parent.parent / "shared" / "spec" / "conformance"
needs_spec = pytest.mark.skipif(not (SPEC_CASES / "expected.json").is_file(),
                                reason="../shared/spec/conformance is not beside this checkout")
VERDICTS = {"verified", "violation"}
SIMULATED = {"safe", "tie", "deadline", "inappropriate-action", "ambiguous"}


def content(path: Path) -> tuple[str, ...]:
    """A model file without its comments and blank lines: what it means."""
    comment = ";;" if path.suffix == ".circa" else "#"
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if comment == ";;":
            line = line.split(";;")[0]
        else:
            line = re.sub(r"(^|\s)#.*$", "", line)
        if line.split():
            lines.append(" ".join(line.split()))
    return tuple(lines)


def case_files() -> list[Path]:
    return sorted(p for p in CASES.iterdir() if p.suffix in (".circa", ".yaml") and p != TABLE)


def test_each_model_is_stored_once():
    seen: dict[tuple, Path] = {}
    for path in case_files() + sorted(MODELS.glob("*.circa")) + sorted(MODELS.glob("*.yaml")):
        if path.suffix == ".yaml":
            # a plan is its text and the domain it names
            domain = yaml.safe_load(path.read_text(encoding="utf-8")).get("domain", "")
            key = (content(path), content(path.parent / domain) if domain else ())
        else:
            key = (content(path), ())
        assert key not in seen, f"{path} repeats {seen[key]}: read the one copy instead"
        seen[key] = path


def test_every_plan_names_a_domain_beside_it():
    for path in case_files():
        if path.suffix == ".yaml" and path.name not in ERRORS:
            domain = yaml.safe_load(path.read_text(encoding="utf-8"))["domain"]
            assert (CASES / domain).is_file(), f"{path.name} names {domain}, which is not in tests/cases"


def test_the_table_is_well_formed():
    assert set(EXPECTED) <= {p.name for p in case_files()}
    for name, row in EXPECTED.items():
        assert set(row) <= {"latency", "zone", "simulator", "error", "why"}, name
        assert name in WHY, f"{name}: say why"
        assert ("error" in row) is (not ({"latency", "zone", "simulator"} & set(row))), name
    assert set(LATENCY.values()) <= VERDICTS and set(ZONE.values()) <= VERDICTS
    assert set(SIMULATOR.values()) <= SIMULATED
    # the exact semantics is never less precise than the latency bounds
    assert not [n for n in LATENCY if LATENCY[n] == "verified" and ZONE.get(n) == "violation"]
    # the simulator never refutes a plan the exact engine verifies
    assert not [n for n in SIMULATOR if SIMULATOR[n] != "safe" and ZONE.get(n) == "verified"]


def test_every_shipped_plan_has_a_row():
    assert sorted(SHIPPED) == sorted(p.name for p in MODELS.glob("*.yaml"))
    for name, row in SHIPPED.items():
        assert set(row) == {"latency", "zone", "why"}, name
        assert {row["latency"], row["zone"]} <= VERDICTS, name
    latency, zone = column("latency", SHIPPED), column("zone", SHIPPED)
    assert not [n for n in latency if latency[n] == "verified" and zone[n] == "violation"]


@needs_spec
def test_the_table_restates_the_specification():
    spec = json.loads((SPEC_CASES / "expected.json").read_text(encoding="utf-8"))
    for name, want in spec.items():
        row = EXPECTED[name]
        assert {k: row[k] for k in want} == want, name


@needs_spec
def test_the_conformance_cases_are_the_specifications_files():
    for spec_file in sorted(SPEC_CASES.iterdir()):
        if spec_file.suffix in (".circa", ".yaml"):
            assert (CASES / spec_file.name).read_bytes() == spec_file.read_bytes(), spec_file.name
