"""``circa-verify check`` vouches for no false statement (issue 12, item 4).

Certificates (latency, coarse and finest; zone; a synthesized controller's)
and zone counterexamples of several cases are written by the tool, then
every field is changed in turn to a false value: booleans flipped, numbers
and times changed, texts edited, values renamed, list items dropped or
added, unknown keys added. ``check`` must exit 1 (or 2 for a file it cannot
read as one) and its message must name the field or the entry it is in.
A zone's bound is the one exception to "changed is false": the zones of a
zone certificate over-approximate (the engine extrapolates), so a changed
bound that states another zone, each bound tight, which keeps the set
inductive and safe, is a true statement and checks valid; a bound that is
not tight, a repeated one, or one that breaks the invariant is rejected.
The informational fields are left alone and named here:
``tool_version`` (which release wrote a certificate), and a counterexample's
``stats`` (the search's own figures) and ``plan`` (how its plan is found,
given here with ``--plan``).

The untouched files must check valid: this also holds the counterexample
checker's second copy of the zone engine's notes and reasons
(:mod:`circa_verify.certify.counterexample`) to the engine's.
"""

from __future__ import annotations

import copy
import json
from fractions import Fraction
from pathlib import Path
from typing import Any, Iterator

import pytest

from circa_verify.cli import main
from circa_verify.language.times import parse_exact_text
from circa_verify.zones.qdbm import QZone

#: fields whose value is informational (not checked; see the module text)
INFORMATIONAL = {"tool_version", "stats", "plan"}

#: (case, extra options): certificates written by ``circa-verify CASE.yaml --cert``
CERTIFICATES = [
    ("emergency", ()),
    ("ghost-benign", ()),
    ("iru", ()),
    ("ghost-benign", ("--engine", "zone")),
    ("iru-margin", ("--engine", "zone")),
]

#: zone counterexamples: an inappropriate ghost, a deadline, an ambiguous
#: state, a run of several steps, a tie
COUNTEREXAMPLES = ["ghost", "fig2", "handover-ambiguous", "iru-late", "emergency-tie", "flicker"]


def _time_plus(text: str) -> str | None:
    try:
        value = parse_exact_text(text)
    except ValueError:
        return None
    return str(value + Fraction(1, 3))


def _time_minus(text: str) -> str:
    return str(parse_exact_text(text) - Fraction(1, 3))


def _mutants(value: Any, path: tuple) -> Iterator[tuple[str, Any]]:
    """False values for one field: (what was done, the new value).

    A step's ``delay`` gets a negative one (another delay may well make
    another run of section 3 to the same failure: a true statement); a
    zone's bound a tighter one (a looser zone may stay inductive: true,
    see :mod:`circa_verify.zones.certcheck`); a loop an index past its
    rules (a repeated one may give the same bounds and proof: true)."""
    if path and path[-1] == "delay" and isinstance(value, str):
        yield "negative", "-" + value if value != "0" else "-1/3"
        return
    if len(path) >= 2 and path[-2] != "zone" and "zone" in path and isinstance(value, str) and _time_plus(value):
        yield "a tighter bound", _time_minus(value)
        yield "a looser bound", _time_plus(value)
        return
    if path and path[-1] == "loop":
        yield "an unknown rule", value + [len(value) + 5]
        yield "first item dropped", value[1:]
        return
    if isinstance(value, bool):
        yield "flipped", not value
    elif isinstance(value, int):
        yield "plus one", value + 1
        if value in (0, 1):
            yield "a boolean", bool(value)  # JSON true is not the index 1
    elif isinstance(value, str):
        later = _time_plus(value)
        if later is not None:
            yield "a later time", later
        else:
            if value.startswith("D_max =") and " < " in value:
                yield "relation flipped", value.replace(" < ", " >= ", 1)
            elif value.startswith("D_max =") and " >= " in value:
                yield "relation flipped", value.replace(" >= ", " < ", 1)
            else:
                yield "edited", value + "-x"
    elif value is None:
        yield "null filled", "1"
    elif isinstance(value, list):
        if value:
            yield "first item dropped", value[1:]
        yield "item added", value + [value[0] if value else 0]
    elif isinstance(value, dict):
        yield "unknown key", {**value, "unknown-key": 1}


def _paths(data: Any, prefix: tuple = ()) -> Iterator[tuple]:
    """Every field's path; of a long list, the first and the last item only."""
    yield prefix
    if isinstance(data, dict):
        for key in sorted(data):
            if key not in INFORMATIONAL:
                yield from _paths(data[key], prefix + (key,))
    elif isinstance(data, list):
        picks = range(len(data)) if len(data) <= 2 else (0, len(data) - 1)
        for k in picks:
            yield from _paths(data[k], prefix + (k,))


def _get(data: Any, path: tuple) -> Any:
    for key in path:
        data = data[key]
    return data


def _set(data: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _names(path: tuple) -> list[str]:
    """Words a message about this field may name it by: the field, or the
    entry it is in (``node 3``, ``step 2``, ``arc 0``, ``bound 1``, ...)."""
    words = [str(k) for k in path if isinstance(k, str)]
    entries = {"nodes": "node", "arcs": "arc", "bounds": "bound", "steps": "step", "response_bounds": "response bound",
               "symbolic_states": "symbolic state"}
    for key, index in zip(path, path[1:]):
        if key in entries and isinstance(index, int):
            words.append(f"{entries[key]} {index}")
            words.append(f"{entries[key]}s")
    aliases = {"lmin": ["L_min"], "dmax": ["D_max", "dmax"], "R": ["response bound"], "sha256": ["stale"],
               "path": ["stale", "does not exist", "not found"], "features": ["features"],
               "cubes": ["node", "initial state"], "transition": ["L_min", "not an edge", "arc", "bound"],
               "target": ["arc", "not stated"], "source": ["arc", "not stated"], "delay": ["step", "delay"],
               "state": ["step", "state", "outcome"], "initial": ["initial"], "zone": ["symbolic state", "zone"],
               "kind": ["kind", "not an edge"], "rules": ["rules"], "clocks": ["clocks"], "response": ["R ="],
               "format": ["format", "zone invariant"], "engine": ["engine", "zone"], "node": ["node"],
               "ghost": ["ghost"], "rule": ["rule"], "id": ["node"], "evidence": ["evidence"],
               "trace": ["trace", "steps"], "verdict": ["verdict"], "reason": ["reason"], "files": ["files", "names no"],
               "domain": ["domain"], "plan": ["plan"], "controller": ["synthesized"], "schedule": ["synthesized"],
               "synthesized": ["synthesized"], "arcs": ["arc"], "bounds": ["L_min", "bound"], "nodes": ["node"],
               "response_bounds": ["response bound"], "symbolic_states": ["symbolic state", "zone", "initial state"],
               "steps": ["step"], "changed": ["change"], "preempted": ["preemption"], "when": ["synthesized"],
               "loop": ["synthesized", "loop"]}
    for word in list(words):
        words += aliases.get(word, [])
    return words


def _another_zone(data: dict, path: tuple) -> bool:
    """Whether the zone at ``path`` (mutated) is stated in canonical form,
    each bound tight: then it is another zone, not a false row of the same."""
    entry = _get(data, path[:path.index("zone")])
    names = ["0"] + data["evidence"]["clocks"]
    rows = entry["zone"]
    zone = QZone.from_constraints(len(names) - 1, [(names.index(r[0]), names.index(r[1]), parse_exact_text(r[3]),
                                                    r[2] == "<") for r in rows])
    canonical = [[names[i], names[j], "<" if strict else "<=", str(value)] for i, j, value, strict in zone.entries()
                 if not (i == 0 and value == 0 and not strict)]
    return not zone.is_empty() and rows == canonical


def _run_check(path: Path, plan: Path | None, capsys) -> tuple[int, str]:
    args = ["check", str(path)] + (["--plan", str(plan)] if plan is not None else [])
    code = main(args)
    captured = capsys.readouterr()
    return code, captured.out + captured.err


def _mutate_all(original: dict, target: Path, plan: Path | None, capsys) -> list[str]:
    """Every mutation of every field: the ones ``check`` did not reject, or
    rejected without naming the field."""
    problems = []
    for path in _paths(original):
        for how, value in _mutants(_get(original, path), path):
            data = _set(copy.deepcopy(original), path, value)
            target.write_text(json.dumps(data))
            code, message = _run_check(target, plan, capsys)
            where = "/".join(map(str, path)) or "(top)"
            if code == 0 and "zone" in path and _another_zone(data, path):
                continue  # a different zone, still inductive: true (see the module text)
            if code not in (1, 2):
                problems.append(f"{where} {how}: exit {code}: {message.strip()}")
            elif not any(word in message for word in _names(path)) and path:
                problems.append(f"{where} {how}: the message names no field: {message.strip()}")
    return problems


@pytest.mark.parametrize("case,options", CERTIFICATES, ids=[f"{c}{'-zone' if o else ''}" for c, o in CERTIFICATES])
def test_every_false_field_of_a_certificate_is_rejected(work, capsys, case, options):
    cert = work / f"{case}.cert.json"
    assert main([str(work / f"{case}.yaml"), "--cert", str(cert), "--quiet", *options]) == 0
    assert _run_check(cert, None, capsys)[0] == 0
    original = json.loads(cert.read_text())
    problems = _mutate_all(original, work / "mutant.cert.json", None, capsys)
    assert not problems, "\n".join(problems)


def test_every_false_field_of_a_synthesized_controllers_certificate_is_rejected(work, capsys):
    plan = work / "open.yaml"
    plan.write_text("domain: emergency.circa\nschedule:\n  test-time: 10ms\ncertificate: open.cert.json\n")
    assert main([str(plan), "--quiet"]) == 0
    cert = work / "open.cert.json"
    original = json.loads(cert.read_text())
    assert "synthesized" in original
    problems = _mutate_all(original, work / "mutant.cert.json", None, capsys)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("case", COUNTEREXAMPLES)
def test_every_false_field_of_a_zone_counterexample_is_rejected(work, capsys, case):
    plan = work / f"{case}.yaml"
    assert main([str(plan), "--engine", "zone", "--format", "json", "--no-cert"]) == 1
    original = json.loads(capsys.readouterr().out)
    trace = work / "trace.json"
    trace.write_text(json.dumps(original))
    code, message = _run_check(trace, plan, capsys)
    assert code == 0 and "valid counterexample" in message, message
    problems = _mutate_all(original, work / "mutant.json", plan, capsys)
    assert not problems, "\n".join(problems)


# -- the cases of issue 12, each by name ------------------------------------------------

def _check_edited(work: Path, capsys, path: Path, change, plan: Path | None = None) -> tuple[int, str]:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))
    return _run_check(path, plan, capsys)


def test_a_false_inequality_text_is_rejected(work, capsys):
    cert = work / "emergency.cert.json"
    assert main([str(work / "emergency.yaml"), "--cert", str(cert), "--quiet"]) == 0

    def claim_the_opposite(data):
        data["evidence"]["bounds"][0]["inequality"] = "D_max = 4 >= L_min = 30"
    code, message = _check_edited(work, capsys, cert, claim_the_opposite)
    assert code == 1 and "`inequality`" in message and "but the inequality of its D_max and L_min is \"D_max = 4 < L_min = 30\"" in message, message


def test_an_initial_node_without_its_flag_is_rejected(work, capsys):
    cert = work / "emergency.cert.json"
    assert main([str(work / "emergency.yaml"), "--cert", str(cert), "--quiet"]) == 0

    def clear_the_flag(data):
        (node,) = [n for n in data["evidence"]["nodes"] if n["initial"]]
        node["initial"] = False
    code, message = _check_edited(work, capsys, cert, clear_the_flag)
    assert code == 1 and "`initial` is false but the node holds an initial state" in message, message


def test_the_finest_claim_is_no_longer_carried(work, capsys):
    cert = work / "emergency.cert.json"
    assert main([str(work / "emergency.yaml"), "--cert", str(cert), "--quiet"]) == 0
    assert "finest" not in cert.read_text()
    code, message = _check_edited(work, capsys, cert, lambda data: data["evidence"].update(finest=True))
    assert code == 1 and "unknown field 'finest'" in message, message


def _zone_counterexample(work: Path, capsys, case: str) -> Path:
    assert main([str(work / f"{case}.yaml"), "--engine", "zone", "--format", "json", "--no-cert"]) == 1
    trace = work / "trace.json"
    trace.write_text(capsys.readouterr().out)
    return trace


def test_a_cleared_failure_flag_is_rejected(work, capsys):
    trace = _zone_counterexample(work, capsys, "fig2")
    code, message = _check_edited(work, capsys, trace, lambda d: d["trace"]["steps"][-1].update(failure=False),
                                  work / "fig2.yaml")
    assert code == 1 and "INVALID counterexample" in message and "`failure` is false but the step reaches FAILURE" in message, message


def test_a_counterexample_that_says_verified_is_rejected(work, capsys):
    trace = _zone_counterexample(work, capsys, "fig2")
    code, message = _check_edited(work, capsys, trace, lambda d: d.update(verdict="verified"), work / "fig2.yaml")
    assert code == 1 and '`verdict` is "verified"' in message, message


def test_a_change_to_a_value_that_does_not_exist_is_rejected(work, capsys):
    trace = _zone_counterexample(work, capsys, "ghost")
    code, message = _check_edited(work, capsys, trace, lambda d: d["trace"]["steps"][0]["changed"][0].update(to="lumen"),
                                  work / "ghost.yaml")
    assert code == 1 and "step 1: `changed`" in message and "lumen" in message, message


def test_only_zone_counterexamples_are_checked(work, capsys):
    trace = _zone_counterexample(work, capsys, "fig2")
    code, message = _check_edited(work, capsys, trace, lambda d: d["trace"].update(engine="simulator"),
                                  work / "fig2.yaml")
    assert code == 2 and "zone counterexamples only" in message, message
