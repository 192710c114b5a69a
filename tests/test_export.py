"""Exports of the closed loop: TChecker and UPPAAL, checked against the
formats as their documentation defines them, against golden files, and
semantically: each exported model is read back by a small parser of the
documented grammar and its zone graph explored; a failure location is
reachable in it exactly when the zone engine reports a violation.

TChecker: ticktac-project/tchecker doc/file-format.md (declarations
``system:``, ``event:``, ``clock:size:id``, ``process:``, ``location:p:id
{attributes}``, ``edge:p:src:tgt:event{attributes}``; attributes
``key:value`` separated by ``:``; clock expressions ``x op c`` and
``x - y op c`` joined by ``&&``; statements ``x = c`` / ``x = y + c``
separated by ``;``). UPPAAL: the flat-1_2 DTD (``nta (imports?,
declaration?, template+, instantiation?, system)``, ``template (name,
parameter?, declaration?, location*, init?, transition*)``, ``location
(name?, label*, urgent?, committed?)``, ``transition (source, target,
label*, nail*)``), guards and invariants as conjunctions, assignments as
comma-separated lists.
"""

from __future__ import annotations

import json
import os
import re
import sys
import xml.etree.ElementTree as ET
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from circa_verify.exporters.tchecker import export_tchecker
from circa_verify.exporters.uppaal import export_uppaal
from circa_verify.language.plan import load_plan
from circa_verify.zones import dbm
from circa_verify.zones.engine import verify_zone

sys.path.insert(0, str(Path(__file__).parent))
from test_zone_properties import plans  # noqa: E402

from casebook import CASES, ZONE  # noqa: E402

EXPECTED = ZONE  # the plans with a zone verdict (tests/cases/expected.yaml)
IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_.]*\Z")
INT = re.compile(r"-?\d+\Z")


@dataclass
class Automaton:
    """What both readers produce: one process, clock constraints only."""

    clocks: list[str] = field(default_factory=list)
    locations: dict[str, dict] = field(default_factory=dict)  # name -> {initial, committed, labels, invariant}
    edges: list[tuple[str, str, list, list]] = field(default_factory=list)  # src, tgt, guard, resets


# -- TChecker: a reader of the documented grammar ----------------------------------


def _tck_atoms(text: str, clocks: set[str], where: str) -> list[tuple[str, str | None, str, int]]:
    """``x op c`` / ``x - y op c`` atoms of a TChecker clock expression."""
    atoms = []
    for atom in text.split("&&"):
        match = re.fullmatch(r"\s*([A-Za-z_][\w.]*)\s*(?:-\s*([A-Za-z_][\w.]*)\s*)?(==|<=|>=|<|>)\s*(-?\d+)\s*", atom)
        assert match, f"{where}: not a clock constraint: {atom!r}"
        x, y, op, c = match.groups()
        assert x in clocks and (y is None or y in clocks), f"{where}: undeclared clock in {atom!r}"
        atoms.append((x, y, op, int(c)))
    return atoms


def _tck_statements(text: str, clocks: set[str], where: str) -> list[tuple[str, str | None, int]]:
    out = []
    for statement in text.split(";"):
        statement = statement.strip()
        if not statement or statement == "nop":
            continue
        match = re.fullmatch(r"([A-Za-z_][\w.]*)\s*=\s*(?:([A-Za-z_][\w.]*)\s*\+\s*)?(-?\d+)", statement)
        assert match, f"{where}: not a clock assignment: {statement!r}"
        x, y, c = match.groups()
        assert x in clocks and (y is None or y in clocks), f"{where}: undeclared clock in {statement!r}"
        out.append((x, y, int(c)))
    return out


def _tck_attributes(text: str, where: str) -> dict[str, str]:
    if not text:
        return {}
    assert text.startswith("{") and text.endswith("}"), f"{where}: attributes must be braced"
    body = text[1:-1].strip()
    if not body:
        return {}
    parts = body.split(":")
    assert len(parts) % 2 == 0, f"{where}: attributes are key:value pairs separated by ':'"
    attributes = {}
    for key, value in zip(parts[0::2], parts[1::2]):
        key, value = key.strip(), value.strip()
        assert IDENT.match(key), f"{where}: bad attribute key {key!r}"
        assert "@" not in value and not re.search(r"\s", value), f"{where}: bad attribute value {value!r}"
        assert key not in attributes, f"{where}: attribute {key} twice"
        attributes[key] = value
    return attributes


def read_tchecker(text: str, ours: bool = True) -> Automaton:
    """Read a TChecker model; with ``ours``, also insist on the forms the
    exporter writes (guards ``x>=c``, invariants ``x<=c``, resets to 0)."""
    auto = Automaton()
    events: set[str] = set()
    processes: set[str] = set()
    first = True
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where = f"line {number}"
        match = re.fullmatch(r"([a-z]+):([^{]*)(\{.*\})?", line)
        assert match, f"{where}: not a declaration: {raw!r}"
        keyword, fields, attrs = match.group(1), match.group(2).split(":"), match.group(3) or ""
        assert keyword in ("system", "event", "clock", "int", "process", "location", "edge", "sync"), where
        assert (keyword == "system") == first, f"{where}: the system declaration comes first, once"
        first = False
        if keyword in ("system", "event", "process"):
            assert len(fields) == 1 and IDENT.match(fields[0]) and not attrs, where
            target = {"event": events, "process": processes}.get(keyword)
            if target is not None:
                assert fields[0] not in target, f"{where}: {keyword} {fields[0]} declared twice"
                target.add(fields[0])
        elif keyword == "clock":
            assert len(fields) == 2 and fields[0] == "1" and IDENT.match(fields[1]), where
            assert fields[1] not in auto.clocks, where
            auto.clocks.append(fields[1])
        elif keyword == "location":
            assert len(fields) == 2 and fields[0] in processes and IDENT.match(fields[1]), where
            assert fields[1] not in auto.locations, f"{where}: location declared twice"
            attributes = _tck_attributes(attrs, where)
            assert set(attributes) <= {"initial", "committed", "urgent", "labels", "invariant"}, where
            for flag in ("initial", "committed", "urgent"):
                assert attributes.get(flag, "") == "", where
            labels = attributes["labels"].split(",") if "labels" in attributes else []
            assert all(IDENT.match(label) for label in labels), where
            invariant = _tck_atoms(attributes["invariant"], set(auto.clocks), where) if "invariant" in attributes else []
            auto.locations[fields[1]] = {
                "initial": "initial" in attributes,
                "committed": "committed" in attributes,
                "labels": labels,
                "invariant": [(x, c) for x, y, op, c in invariant if op == "<=" and y is None],
            }
            if ours:
                assert len(auto.locations[fields[1]]["invariant"]) == len(invariant), f"{where}: unexpected invariant"
        elif keyword == "edge":
            assert len(fields) == 4 and fields[0] in processes, where
            source, target, event = fields[1:]
            assert source in auto.locations and target in auto.locations, f"{where}: undeclared location"
            assert event in events, f"{where}: undeclared event {event}"
            attributes = _tck_attributes(attrs, where)
            assert set(attributes) <= {"provided", "do"}, where
            guard = _tck_atoms(attributes["provided"], set(auto.clocks), where) if "provided" in attributes else []
            statements = _tck_statements(attributes.get("do", ""), set(auto.clocks), where)
            if ours:
                assert all(op == ">=" and y is None for x, y, op, c in guard), f"{where}: unexpected guard form"
                assert all(y is None and c == 0 for x, y, c in statements), f"{where}: only resets to 0 expected"
            auto.edges.append((source, target, [(x, c) for x, y, op, c in guard], [x for x, y, c in statements]))
        else:
            pytest.fail(f"{where}: unexpected {keyword} declaration")
    assert processes, "no process"
    assert any(loc["initial"] for loc in auto.locations.values()), "no initial location"
    return auto


# -- UPPAAL: the documented XML structure --------------------------------------------


def _sequence_ok(tags: list[str], pattern: str) -> bool:
    return re.fullmatch(pattern, "".join(f"<{t}>" for t in tags)) is not None


def read_uppaal(xml_text: str, query: str) -> Automaton:
    assert xml_text.startswith('<?xml version="1.0" encoding="utf-8"?>')
    assert "<!DOCTYPE nta PUBLIC '-//Uppaal Team//DTD Flat System 1.1//EN'" in xml_text
    root = ET.fromstring(xml_text)
    assert root.tag == "nta"
    assert _sequence_ok([c.tag for c in root], r"(<imports>)?(<declaration>)?(<template>)+(<instantiation>)?<system>")
    auto = Automaton()
    declaration = root.find("declaration").text or ""
    code = re.sub(r"//[^\n]*", "", declaration).strip()
    if code:
        match = re.fullmatch(r"clock\s+([A-Za-z_]\w*(?:\s*,\s*[A-Za-z_]\w*)*)\s*;", code)
        assert match, f"unexpected declarations: {code!r}"
        auto.clocks = [c.strip() for c in match.group(1).split(",")]
    templates = root.findall("template")
    assert len(templates) == 1
    template = templates[0]
    assert _sequence_ok([c.tag for c in template],
                        r"<name>(<parameter>)?(<declaration>)?(<location>)*(<init>)?(<transition>)*")
    name = template.find("name").text
    assert re.fullmatch(r"system\s+" + re.escape(name) + r"\s*;", root.find("system").text.strip())
    ids = {}
    for location in template.findall("location"):
        assert _sequence_ok([c.tag for c in location], r"(<name>)?(<label>)*(<urgent>)?(<committed>)?")
        loc_id = location.get("id")
        assert loc_id and loc_id not in ids
        loc_name = location.find("name").text
        assert re.fullmatch(r"[A-Za-z_]\w*", loc_name)
        ids[loc_id] = loc_name
        invariant = []
        for label in location.findall("label"):
            assert label.get("kind") == "invariant"
            for atom in label.text.split("&&"):
                match = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*<=\s*(\d+)\s*", atom)
                assert match and match.group(1) in auto.clocks, atom
                invariant.append((match.group(1), int(match.group(2))))
        auto.locations[loc_name] = {"initial": False, "committed": location.find("committed") is not None,
                                    "labels": [], "invariant": invariant}
    init = template.find("init").get("ref")
    assert init in ids
    auto.locations[ids[init]]["initial"] = True
    for transition in template.findall("transition"):
        assert _sequence_ok([c.tag for c in transition], r"<source><target>(<label>)*(<nail>)*")
        source, target = transition.find("source").get("ref"), transition.find("target").get("ref")
        assert source in ids and target in ids
        guard, resets = [], []
        for label in transition.findall("label"):
            kind = label.get("kind")
            assert kind in ("guard", "assignment"), kind
            if kind == "guard":
                for atom in label.text.split("&&"):
                    match = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*>=\s*(\d+)\s*", atom)
                    assert match and match.group(1) in auto.clocks, atom
                    guard.append((match.group(1), int(match.group(2))))
            else:
                for assignment in label.text.split(","):
                    match = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*=\s*0\s*", assignment)
                    assert match and match.group(1) in auto.clocks, assignment
                    resets.append(match.group(1))
        auto.edges.append((ids[source], ids[target], guard, resets))
    # the query: A[] not (P.l or ...), naming existing locations
    lines = [l for l in query.splitlines() if l.strip() and not l.strip().startswith("/*")]
    assert len(lines) == 1
    match = re.fullmatch(r"A\[\] not \((.+)\)", lines[0].strip())
    assert match, lines[0]
    for term in match.group(1).split(" or "):
        process, _, location = term.partition(".")
        assert process == name and location in auto.locations, term
        auto.locations[location]["labels"].append("failure")
    return auto


# -- reachability in a read-back automaton ----------------------------------------------


def failure_reachable(auto: Automaton) -> bool:
    """Zone-graph reachability of a 'failure'-labelled location, from the
    text alone (dbm primitives; LU bounds from the model's own constants)."""
    index = {c: k + 1 for k, c in enumerate(auto.clocks)}
    n = len(auto.clocks)
    lower = np.full(n + 1, -(1 << 40), dtype=np.int64)
    upper = np.full(n + 1, -(1 << 40), dtype=np.int64)
    lower[0] = upper[0] = 1 << 40
    for _, _, guard, _ in auto.edges:
        for x, c in guard:
            lower[index[x]] = max(lower[index[x]], c)
    for loc in auto.locations.values():
        for x, c in loc["invariant"]:
            upper[index[x]] = max(upper[index[x]], c)
    out: dict[str, list] = {}
    for source, target, guard, resets in auto.edges:
        out.setdefault(source, []).append((target, guard, resets))

    def settle(zone, name):
        loc = auto.locations[name]
        for x, c in loc["invariant"]:
            if not dbm.constrain(zone, index[x], 0, dbm.bound(c)):
                return None
        if loc["committed"]:
            return zone
        dbm.up(zone)
        for x, c in loc["invariant"]:
            dbm.constrain(zone, index[x], 0, dbm.bound(c))
        return zone if dbm.extrapolate_lu(zone, lower, upper) else None

    passed: dict[str, list] = {}
    queue = deque()
    for name, loc in auto.locations.items():
        if loc["initial"]:
            zone = settle(dbm.zero(n), name)
            if zone is not None:
                if "failure" in loc["labels"]:
                    return True
                passed.setdefault(name, []).append(zone)
                queue.append((name, zone))
    while queue:
        name, zone = queue.popleft()
        for target, guard, resets in out.get(name, ()):
            new = zone.copy()
            ok = all(dbm.constrain(new, index[x], 0, dbm.bound(c)) for x, c in auto.locations[name]["invariant"])
            ok = ok and all(dbm.constrain(new, 0, index[x], dbm.bound(-c)) for x, c in guard)
            if not ok:
                continue
            for x in resets:
                dbm.reset(new, index[x])
            new = settle(new, target)
            if new is None:
                continue
            if "failure" in auto.locations[target]["labels"]:
                return True
            if any(dbm.includes(old, new) for old in passed.get(target, ())):
                continue
            passed.setdefault(target, []).append(new)
            queue.append((target, new))
    return False


# -- the tests ---------------------------------------------------------------------------


def test_the_reader_accepts_the_documented_forms_and_rejects_others():
    sample = "\n".join([
        "# a model in the documented syntax, every form the reader knows",
        "system:sample",
        "event:go",
        "clock:1:u",
        "clock:1:w",
        "process:Q",
        "location:Q:a{initial: : labels: one,two}",
        "location:Q:b{committed:}",
        "location:Q:c{urgent: : invariant: u<=4&&w-u<=2}",
        "location:Q:d",
        "edge:Q:a:b:go{provided: u==1&&u-w>=0 : do: w=0;u=w+3}",
        "edge:Q:b:c:go",
        "edge:Q:c:d:go{}",
    ])
    auto = read_tchecker(sample, ours=False)
    assert set(auto.locations) == {"a", "b", "c", "d"} and len(auto.edges) == 3
    for broken in (
        sample.replace("system:sample\n", "") + "\nsystem:sample",  # system must come first
        sample.replace("event:go", "event:stop"),  # undeclared event
        sample.replace("clock:1:w", "clock:1:v"),  # undeclared clock
        sample.replace("{committed:}", "{committed}"),  # attributes are key:value
        sample.replace("u<=4&&w-u<=2", "u<=4&&w<="),  # a comparison without its integer term
    ):
        with pytest.raises(AssertionError):
            read_tchecker(broken, ours=False)



@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_tchecker_export_parses_and_means_the_zone_verdict(name, case):
    plan = case(name)
    auto = read_tchecker(export_tchecker(plan, "states"))
    violated = not verify_zone(plan).verified
    assert failure_reachable(auto) is violated
    assert "failure" in auto.locations and "failure" in auto.locations["failure"]["labels"]


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_uppaal_export_has_the_documented_structure_and_means_the_zone_verdict(name, case):
    plan = case(name)
    xml_text, query = export_uppaal(plan, "states")
    auto = read_uppaal(xml_text, query)
    assert failure_reachable(auto) is (not verify_zone(plan).verified)


def test_several_initial_states_get_a_committed_start_location():
    plan = load_plan(CASES / "fig2.yaml")  # no INITIAL: every state is initial
    auto = read_tchecker(export_tchecker(plan, "states"))
    initial = [name for name, loc in auto.locations.items() if loc["initial"]]
    assert initial == ["start"] and auto.locations["start"]["committed"]
    assert len([e for e in auto.edges if e[0] == "start"]) == plan.domain.state_count()
    uppaal = read_uppaal(*export_uppaal(plan, "states"))
    assert [n for n, loc in uppaal.locations.items() if loc["initial"]] == ["start"]


def test_ambiguous_locations_are_failure_labelled(tmp_path):
    (tmp_path / "d.circa").write_text(
        "FEATURES\n  a: T nil\n  b: T nil\nINITIAL ((a nil) (b nil))\n"
        "EVENT ea\n  PRECONDS: ((a nil))\n  POSTCONDS: ((a T))\n"
        "EVENT eb\n  PRECONDS: ((b nil))\n  POSTCONDS: ((b T))\n"
        "ACTION fa\n  PRECONDS: ((a T))\n  POSTCONDS: ((a nil))\n  WORST-CASE-EXEC-TIME: 1 [seconds]\n"
        "ACTION fb\n  PRECONDS: ((b T))\n  POSTCONDS: ((b nil))\n  WORST-CASE-EXEC-TIME: 1 [seconds]\n"
    )
    (tmp_path / "p.yaml").write_text(
        "domain: d.circa\ncontroller:\n  - when: {a: T}\n    do: fa\n  - when: {b: T}\n    do: fb\n"
    )
    plan = load_plan(tmp_path / "p.yaml")
    verdict = verify_zone(plan)
    assert not verdict.verified and verdict.trace.reason.kind == "ambiguous"
    text = export_tchecker(plan, "states")
    auto = read_tchecker(text)
    ambiguous = [n for n, loc in auto.locations.items() if "ambiguous" in loc["labels"]]
    assert ambiguous and all("failure" in auto.locations[n]["labels"] for n in ambiguous)
    assert failure_reachable(auto)
    xml_text, query = export_uppaal(plan, "states")
    assert all(f"P.{n}" in query for n in ambiguous)


KEYWORD_DOMAIN = """FEATURES
  alarm: T nil
INITIAL ((alarm nil))
EVENT sync
  PRECONDS: ((alarm nil))
  POSTCONDS: ((alarm T))
TEMPORAL int
  PRECONDS: ((alarm T))
  POSTCONDS: ((failure T))
  MIN-DELAY: {deadline} [seconds]
ACTION event
  PRECONDS: ((alarm T))
  POSTCONDS: ((alarm nil))
  WORST-CASE-EXEC-TIME: {wcet}
"""


def _keyword_plan(tmp_path, deadline: str, wcet: str):
    (tmp_path / "kw.circa").write_text(KEYWORD_DOMAIN.format(deadline=deadline, wcet=wcet))
    (tmp_path / "kw.yaml").write_text("domain: kw.circa\ncontroller:\n  - when: {alarm: T}\n    do: event\n")
    return load_plan(tmp_path / "kw.yaml")


def test_transitions_named_like_keywords_get_legal_names(tmp_path):
    """``sync``, ``int`` and ``event`` are TChecker keywords (and ``int`` is
    UPPAAL's): the exports rename them, and still mean the zone verdict."""
    plan = _keyword_plan(tmp_path, "36", "1 [seconds]")
    text = export_tchecker(plan, "states")
    declared = re.findall(r"^event:(\S+)$", text, re.MULTILINE)
    assert set(declared) == {"id_sync", "id_int", "id_event"}
    assert not re.search(r"^edge:[^#]*:(sync|int|event)\{", text, re.MULTILINE)
    auto = read_tchecker(text)
    assert failure_reachable(auto) is (not verify_zone(plan).verified)
    from circa_verify.exporters.common import RESERVED

    xml_text, query = export_uppaal(plan, "states")
    uppaal = read_uppaal(xml_text, query)
    names = set(uppaal.locations) | set(re.findall(r"\b(x_\w+|e[01])\b", xml_text))
    assert names and not names & RESERVED


def test_constants_beyond_the_tools_dbms_are_refused(tmp_path):
    """A 1 us WCET beside a 3600 s deadline puts 1.8e9 ticks in a guard:
    past the 2^30 - 1 both tools' DBMs hold, so no model is written."""
    from circa_verify.cli import main
    from circa_verify.language.errors import InputError

    plan = _keyword_plan(tmp_path, "3600", "1 [us]")
    with pytest.raises(InputError, match="beyond the 1073741823"):
        export_tchecker(plan, "states")
    out = tmp_path / "kw.tck"
    assert main(["export", str(tmp_path / "kw.yaml"), "--to", "tchecker", "-o", str(out)]) == 2
    assert not out.exists()
    assert verify_zone(plan).verified is not None      # the zone engine has no such limit


GOLDEN_CASES = ["ghost.yaml", "fig2.yaml", "iru-margin.yaml", "handover-split.yaml"]


@pytest.mark.parametrize("name", GOLDEN_CASES)
def test_exports_match_golden_files(name, case, golden):
    plan = case(name)
    stem = name.rsplit(".", 1)[0]
    xml_text, query = export_uppaal(plan, "states")
    produced = {f"{stem}.tck": export_tchecker(plan, "states"), f"{stem}.xml": xml_text, f"{stem}.q": query}
    for filename, text in produced.items():
        golden(f"export-{filename}", text)  # tests/golden/export-<case>.<tck|xml|q>


def test_export_is_deterministic():
    plan = load_plan(CASES / "handover-split.yaml")
    assert export_tchecker(plan, "states") == export_tchecker(load_plan(CASES / "handover-split.yaml"), "states")
    assert export_uppaal(plan, "states") == export_uppaal(load_plan(CASES / "handover-split.yaml"), "states")


# -- random plans: the exported models mean what the engine decides ---------------------


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_exports_of_random_plans_parse_and_agree_with_the_engine(plan):
    violated = not verify_zone(plan).verified
    assert failure_reachable(read_tchecker(export_tchecker(plan, "states"))) is violated
    assert failure_reachable(read_uppaal(*export_uppaal(plan, "states"))) is violated
