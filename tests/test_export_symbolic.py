"""The symbolic encoding of the exports (issue 13, item 3;
``circa_verify/exporters/symbolic.py``): its size grows with the domain and
the controller, not with the state space; its UPPAAL XML keeps the structure
UPPAAL's format defines (``nta`` holding ``declaration``, ``template``s,
``system``, ``queries``; variables declared with their ranges); the command
line writes it by default and the per-state encoding on
``--encoding states``. What the models mean is checked by ``tck-reach`` in
``test_tchecker_peer.py`` and, for the per-state encoding, by the reader in
``test_export.py``.
"""

from __future__ import annotations

import re
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from circa_verify.cli import main
from circa_verify.exporters.tchecker import export_tchecker
from circa_verify.exporters.uppaal import export_uppaal
from circa_verify.language.families import alarms_min_whole_deadline, load_member, write_member

sys.path.insert(0, str(Path(__file__).parent))
from casebook import ZONE  # noqa: E402

LIMIT = 200_000  # bytes: the target for alarms N = 10


@pytest.mark.parametrize("deadline_offset", [0, -1])
def test_alarms_10_exports_in_under_200_kb(deadline_offset):
    plan = load_member("alarms", 10, alarms_min_whole_deadline(10) + deadline_offset)
    tchecker = export_tchecker(plan)
    xml_text, query = export_uppaal(plan)
    assert len(tchecker.encode()) < LIMIT and len(xml_text.encode()) < LIMIT
    # one integer per feature, no location per state
    assert len(re.findall(r"^int:1:0:2:0:f_alarm_\d+$", tchecker, re.M)) == 10
    assert len(re.findall(r"^location:W:", tchecker, re.M)) == 3  # start, run, failure


def test_the_export_grows_linearly_with_the_alarms():
    sizes = [len(export_tchecker(load_member("alarms", n, 100))) for n in (4, 8)]
    assert sizes[1] < 4 * sizes[0]  # the state space grows 81-fold


def _check_uppaal_structure(xml_text: str, query: str) -> None:
    root = ET.fromstring(xml_text.split("\n", 2)[2])
    assert root.tag == "nta"
    tags = [child.tag for child in root]
    assert tags[0] == "declaration" and tags[-2:] == ["system", "queries"]
    assert set(tags[1:-2]) == {"template"}
    declaration = root.find("declaration").text
    integers = re.findall(r"\bint\[(-?\d+),(-?\d+)\] (\w+) = (-?\d+);", declaration)
    assert {"rule", "ghost"} <= {name for _, _, name, _ in integers}
    for lo, hi, name, init in integers:
        assert int(lo) <= int(init) <= int(hi), name
    functions = set(re.findall(r"void (update_\d+)\(\)", declaration))
    channels = set(re.findall(r"broadcast chan (\w+);", declaration))
    names = []
    for template in root.findall("template"):
        name = template.find("name").text
        names.append(name)
        ids = {loc.get("id") for loc in template.findall("location")}
        assert template.find("init").get("ref") in ids
        for transition in template.findall("transition"):
            assert transition.find("source").get("ref") in ids and transition.find("target").get("ref") in ids
            for label in transition.findall("label"):
                if label.get("kind") == "assignment" and label.text.startswith("update_"):
                    assert label.text[:-2] in functions
                if label.get("kind") == "synchronisation":
                    assert label.text[:-1] in channels and label.text[-1] in "!?"
    assert root.find("system").text == f"system {', '.join(names)};"
    assert names[0] == "W" and "failure" in [loc.find("name").text for loc in root.find("template").findall("location")]
    formula = root.find("queries/query/formula").text
    assert formula == "A[] not (W.failure)" and query.strip().endswith(formula)


@pytest.mark.parametrize("name", sorted(ZONE))
def test_uppaal_symbolic_export_has_the_documented_structure(name, case):
    _check_uppaal_structure(*export_uppaal(case(name)))


def test_uppaal_symbolic_export_of_alarms_has_the_documented_structure():
    _check_uppaal_structure(*export_uppaal(load_member("alarms", 3, 21)))


def test_the_command_line_writes_the_symbolic_encoding_unless_told_states(tmp_path, capsys):
    _, plan = write_member(tmp_path, "alarms", 2, 10)
    symbolic, states = tmp_path / "s.tck", tmp_path / "p.tck"
    assert main(["export", str(plan), "--to", "tchecker", "-o", str(symbolic)]) == 0
    assert main(["export", str(plan), "--to", "tchecker", "--encoding", "states", "-o", str(states)]) == 0
    assert "int:1:0:2:0:f_alarm_1" in symbolic.read_text() and "process:Y" in symbolic.read_text()
    assert "int:" not in states.read_text() and "process:P" in states.read_text()
    capsys.readouterr()
    assert main(["export", str(plan), "--to", "tchecker", "--encoding", "compact", "-o", str(tmp_path / "x.tck")]) == 2
    assert "compact" in capsys.readouterr().err


def test_the_api_names_the_encodings_it_knows(case):
    from circa_verify import api
    from circa_verify.language.errors import InputError

    assert "int:1:" in api.export(case("ghost.yaml"), "tchecker").model
    with pytest.raises(InputError, match="unknown export encoding 'state'.*states"):
        api.export(case("ghost.yaml"), "tchecker", encoding="state")


@pytest.mark.parametrize("name", sorted(ZONE))
def test_symbolic_invariants_bound_clocks_only_and_z_is_cleared_before_y_copies_it(name, case):
    """The processes' locations carry clock bounds only (no move is chosen
    by an invariant that filters it), and in every step creating a ghost
    ``Z`` clears ``z`` before ``Y`` copies ``z := y`` (TChecker applies a
    synchronisation's updates in the order listed: the other way round the
    ghost would get a fresh deadline)."""
    text = export_tchecker(case(name))
    clocks = set(re.findall(r"^clock:1:(\w+)$", text, re.M))
    for invariant in re.findall(r"invariant: ([^}:]*)", text):
        for atom in invariant.split("&&"):
            assert atom.strip().split("<=")[0] in clocks, invariant
    copies = {event for event in re.findall(r"^edge:Y:\w+:\w+:(\w+)\{.*do: z=y; y=0\}$", text, re.M)}
    for line in re.findall(r"^sync:.*$", text, re.M):
        moves = [move.split("@") for move in line.split(":")[1:]]
        if any(process == "Y" and event in copies for process, event in moves):
            names = [process for process, _ in moves]
            assert "Z" in names and names.index("Z") < names.index("Y"), line
