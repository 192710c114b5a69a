"""The domain language (INTERFACE.md section 1): parsing, the model it
builds, and every check with its file:line:col."""

from __future__ import annotations

import os
from fractions import Fraction
from pathlib import Path

import pytest

from casebook import input_error, located_errors
from circa_verify.language.errors import InputError
from circa_verify.language.grammar import grammar_text, load_domain, parse_domain
from circa_verify.language.model import BOOLEAN_VALUES, Kind, Outcome

DATA = Path(__file__).parent / "cases"


def located(error: InputError, path: str, line: int, column: int | None = None) -> str:
    """Assert the rendered error starts with path:line[:col]: error: and
    return the rendered text."""
    text = str(error)
    head = text.splitlines()[0]
    if column is None:
        assert head.startswith(f"{path}:{line}:"), text
        assert ": error: " in head, text
    else:
        assert head.startswith(f"{path}:{line}:{column}: error: "), text
    return text


def file_error(path: str, line: int, column: int | None = None) -> str:
    """Load the domain file ``path``, assert the error is located at
    ``path:line[:column]`` and return the rendered text."""
    with pytest.raises(InputError) as caught:
        load_domain(path)
    return located(caught.value, path, line, column)


def parse_error(text: str, line: int, column: int, *fragments: str, path: str = "m.circa") -> str:
    with pytest.raises(InputError) as caught:
        parse_domain(text, path)
    rendered = located(caught.value, path, line, column)
    for fragment in fragments:
        assert fragment in rendered, rendered
    return rendered


# -- Figure 2 and the shipped grammar --------------------------------------------


def test_grammar_ships_as_package_resource():
    assert "start:" in grammar_text()


def test_figure2_loads_verbatim():
    domain = load_domain(str(DATA / "fig2.circa"))
    assert [t.name for t in domain.transitions] == ["emergency-alert", "emergency-failure", "push-emergency-button"]
    assert [t.kind for t in domain.transitions] == [Kind.EVENT, Kind.TEMPORAL, Kind.ACTION]
    alert, failure, push = domain.transitions
    assert failure.min_delay == 30 and failure.dmin == Fraction(30) and failure.dmax is None
    assert failure.outcomes == (Outcome(failure=True),)
    assert push.wcet == Fraction(2)
    assert push.outcomes[0].as_dict() == {"emergency": "nil", "robot-position": "over-button"}
    assert alert.pre[0].feature == "emergency" and alert.pre[0].allowed == {"nil"}
    # no INITIAL block: every state is initial
    assert not domain.has_initial and domain.initial == ()
    assert domain.name is None


def test_figure2_inference_makes_part_in_gripper_boolean():
    domain = load_domain(str(DATA / "fig2.circa"))
    gripper = domain.feature("part-in-gripper")
    assert gripper.values == BOOLEAN_VALUES and gripper.is_boolean and not gripper.declared
    assert domain.feature("robot-position").values == ("over-button",)
    assert domain.feature_names == ("emergency", "part-in-gripper", "robot-position")
    assert domain.state_count() == 4


def test_spans_point_at_the_source():
    path = str(DATA / "fig2.circa")
    domain = load_domain(path)
    failure = domain.transition("emergency-failure")
    assert (failure.span.path, failure.span.line, failure.span.column) == (path, 5, 1)
    lit = domain.transition("push-emergency-button").pre[0]
    assert (lit.span.line, lit.span.column) == (11, 14)
    assert domain.feature("emergency").span.line == 2


def test_declared_domain_with_everything():
    domain = load_domain(str(DATA / "puma-interface.circa"))
    assert domain.name == "puma"
    assert domain.feature("part-in-gripper").values == ("nil", "square", "triangle")
    assert all(f.declared for f in domain.features)
    assert domain.has_initial and [str(l) for l in domain.initial] == ["(emergency nil)", "(part-in-gripper nil)"]
    assert [str(l) for l in domain.goals] == ["(part-in-box T)"]
    push = domain.transition("push-emergency-button")
    negated = push.pre[1]
    assert negated.negated and negated.allowed == {"over-button", "over-conveyor", "over-table"}
    assert str(negated) == "(NOT (robot-position over-box))"
    grab = domain.transition("grab")
    assert grab.wcet == Fraction(1, 2)
    assert grab.pre[1].allowed == {"square", "triangle"} and str(grab.pre[1]) == "(part-type (ONE-OF square triangle))"
    assert [o.as_dict() for o in grab.outcomes] == [{"part-in-gripper": "square"}, {"part-in-gripper": "triangle"}]
    assert domain.transition("put-in-box").wcet == Fraction(3, 2)


@pytest.mark.parametrize("name", ["emergency.circa", "iru.circa", "ghost-benign.circa", "handover.circa"])
def test_conformance_like_files_load(name):
    domain = load_domain(str(DATA / name))
    assert domain.transitions


def test_reliable_temporal_bounds_and_a_value_set():
    iru = load_domain(str(DATA / "iru.circa"))
    warms = iru.transition("iru-warms")
    assert warms.kind is Kind.RELIABLE and (warms.dmin, warms.dmax) == (5, 8)
    lost = iru.transition("lost-in-space")
    assert lost.pre[1].allowed == {"off", "warming"}


def test_no_preconds_means_always_enabled():
    domain = load_domain(str(DATA / "ghost-benign.circa"))
    assert domain.transition("switch-off").pre == ()


def test_case_and_underscore_insensitive():
    domain = parse_domain(
        "domain Puma_Arm\n"
        "features\n  Part_In_Gripper : T NIL\n  MODE: Fast_Mode slow\n"
        "initial ((PART-IN-GRIPPER nil))\n"
        "reliable_temporal Warm_Up preconds: ((part_in_gripper t)) postconds: ((mode FAST-MODE))\n"
        "  min_delay: 1 [S] Max-Delay: 2 [SECONDS]\n"
        "Action GRAB PreConds: ((mode (one_of fast-mode SLOW)))\n"
        "  PostConds: (One-Of ((Part_in_gripper T)) ((failure t)))\n"
        "  worst_case_exec_time: 5 [MS]\n",
        "m.circa",
    )
    assert domain.name == "puma-arm"
    assert domain.feature_names == ("part-in-gripper", "mode")
    assert domain.feature("mode").values == ("fast-mode", "slow")
    warm = domain.transition("warm-up")
    assert warm.kind is Kind.RELIABLE and warm.pre[0].allowed == {"T"} and (warm.dmin, warm.dmax) == (1, 2)
    grab = domain.transition("grab")
    assert grab.outcomes == (Outcome((("part-in-gripper", "T"),)), Outcome(failure=True))
    assert grab.wcet == Fraction(5, 1000)


def test_blocks_in_any_order_and_comments():
    domain = load_domain(str(DATA / "emergency.circa"))  # INITIAL comes last there
    assert domain.has_initial and len(domain.initial) == 2
    text = "EVENT a ;; c\n POSTCONDS: ((x T)) ; trailing ( not a paren\nFEATURES ;; late\n x: T nil\n"
    assert parse_domain(text, "m.circa").feature("x").declared


@pytest.mark.parametrize(
    "written, seconds",
    [
        ("30", Fraction(30)),
        ("2.0 [seconds]", Fraction(2)),
        ("500 [ms]", Fraction(1, 2)),
        ("29999 [ms]", Fraction(29999, 1000)),
        ("0.1", Fraction(1, 10)),
        ("250 [us]", Fraction(1, 4000)),
        ("1 [second]", Fraction(1)),
        ("3 [milliseconds]", Fraction(3, 1000)),
        ("7 [microseconds]", Fraction(7, 1_000_000)),
        ("1.5 [s]", Fraction(3, 2)),
    ],
)
def test_times_are_exact(written, seconds):
    domain = parse_domain(f"ACTION a POSTCONDS: ((x T)) WORST-CASE-EXEC-TIME: {written}", "m.circa")
    wcet = domain.transition("a").wcet
    assert isinstance(wcet, Fraction) and wcet == seconds


def test_inference_keeps_non_boolean_values_in_order_of_use():
    domain = parse_domain(
        "EVENT a PRECONDS: ((pos left) (NOT (pos middle))) POSTCONDS: ((pos right) (flag T))", "m.circa")
    assert domain.feature("pos").values == ("left", "middle", "right")
    assert domain.feature("flag").values == ("T", "nil")
    assert domain.transition("a").pre[1].allowed == {"left", "right"}


def test_empty_postcondition_is_a_self_loop():
    domain = parse_domain("ACTION log PRECONDS: ((x T)) POSTCONDS: () WORST-CASE-EXEC-TIME: 1", "m.circa")
    assert domain.transition("log").outcomes == (Outcome(),)


def test_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.circa"
    path.write_bytes("\ufeffEVENT a POSTCONDS: ((x T))\n".encode("utf-8"))
    assert load_domain(str(path)).transition("a")


# -- syntax errors ------------------------------------------------------------------


def test_conformance_bad_syntax_reports_line_3():
    text = file_error(str(DATA / "bad-syntax.circa"), 3, 3)
    assert "found POSTCONDS where a closing parenthesis was expected" in text
    assert "the '(' at line 2, column 13 is not closed" in text
    # source line and caret
    assert "  POSTCONDS: ((light T))" in text and "\n    ^^^^^^^^^" in text


#: the syntax errors: domain text -> where the error is and what it says
#: (tests/located-errors.yaml, section syntax, read by casebook.located_errors)
SYNTAX_ERRORS = located_errors("syntax")


@pytest.mark.parametrize("name", list(SYNTAX_ERRORS))
def test_syntax_error_is_located(name):
    text, line, column, fragments = SYNTAX_ERRORS[name]
    parse_error(text, line, column, *fragments)


# -- semantic checks ------------------------------------------------------------------


def test_conformance_bad_temporal_reports_the_temporal_line():
    text = file_error(str(DATA / "bad-temporal.circa"), 6, 1)
    assert "TEMPORAL burn-out has no MIN-DELAY" in text
    assert "hint:" in text


#: the errors in well-formed domain texts: text -> where the error is and what it says
#: (tests/located-errors.yaml, section domain, read by casebook.located_errors)
DOMAIN_ERRORS = located_errors("domain")


@pytest.mark.parametrize("name", list(DOMAIN_ERRORS))
def test_domain_error_is_located(name):
    text, line, column, fragments = DOMAIN_ERRORS[name]
    parse_error(text, line, column, *fragments)


@pytest.mark.parametrize(
    "kind, fields, line, col, fragment",
    [
        ("RELIABLE-TEMPORAL", "MIN-DELAY: 1", 1, 1, "RELIABLE-TEMPORAL r has no MAX-DELAY"),
        ("RELIABLE-TEMPORAL", "MAX-DELAY: 1", 1, 1, "RELIABLE-TEMPORAL r has no MIN-DELAY"),
        ("ACTION", "", 1, 1, "ACTION r has no WORST-CASE-EXEC-TIME"),
        ("TEMPORAL", "", 1, 1, "TEMPORAL r has no MIN-DELAY"),
        ("EVENT", "\nMIN-DELAY: 1", 2, 1, "EVENT r cannot have MIN-DELAY"),
        ("EVENT", "\nWORST-CASE-EXEC-TIME: 1", 2, 1, "EVENT r cannot have WORST-CASE-EXEC-TIME"),
        ("TEMPORAL", "MIN-DELAY: 1\nMAX-DELAY: 2", 2, 1, "TEMPORAL r cannot have MAX-DELAY"),
        ("ACTION", "WORST-CASE-EXEC-TIME: 1\nMIN-DELAY: 2", 2, 1, "ACTION r cannot have MIN-DELAY"),
        ("RELIABLE-TEMPORAL", "MIN-DELAY: 1 MAX-DELAY: 2\nWORST-CASE-EXEC-TIME: 1", 2, 1,
         "RELIABLE-TEMPORAL r cannot have WORST-CASE-EXEC-TIME"),
    ],
)
def test_timing_fields_per_kind(kind, fields, line, col, fragment):
    parse_error(f"{kind} r POSTCONDS: ((x T)) {fields}", line, col, fragment)


def test_min_equal_max_is_fine():
    domain = parse_domain("RELIABLE-TEMPORAL r POSTCONDS: ((x T)) MIN-DELAY: 1 MAX-DELAY: 1000 [ms]", "m.circa")
    assert domain.transition("r").dmax == domain.transition("r").dmin == 1


@pytest.mark.parametrize(
    "text, line, col, fragment",
    [
        ("EVENT a PRECONDS: ((failure T)) POSTCONDS: ((x T))", 1, 21, "failure cannot appear in the PRECONDS of a"),
        ("INITIAL ((failure nil))\nEVENT a POSTCONDS: ((x T))", 1, 11, "failure cannot appear in INITIAL"),
        ("GOALS ((failure T))\nEVENT a POSTCONDS: ((x T))", 1, 9, "failure cannot appear in GOALS"),
        ("FEATURES\n failure: T nil\nEVENT a POSTCONDS: ((x T))", 2, 2, "failure is not a feature"),
        ("EVENT a POSTCONDS: ((failure T) (x T))", 1, 21, "(failure T) must be the only postcondition"),
        ("EVENT a POSTCONDS: ((x T) (failure T))", 1, 27, "(failure T) must be the only postcondition"),
        ("EVENT a POSTCONDS: ((failure nil))", 1, 21, "failure can only be written (failure T)"),
        ("EVENT a POSTCONDS: ((NOT (failure T)))", 1, 21, "failure can only be written (failure T)"),
        ("EVENT a POSTCONDS: (ONE-OF ((x T)) ((failure T) (x nil)))", 1, 37,
         "(failure T) must be the only postcondition"),
    ],
)
def test_failure_only_as_failure_t_in_postconds(text, line, col, fragment):
    parse_error(text, line, col, fragment)


def test_failure_in_one_of_member():
    domain = parse_domain("EVENT a POSTCONDS: (ONE-OF ((x T)) ((failure T)))", "m.circa")
    assert domain.transition("a").outcomes == (Outcome((("x", "T"),)), Outcome(failure=True))
    assert domain.transition("a").leads_to_failure
    assert domain.feature_names == ("x",)  # failure is no feature


def test_missing_file_and_bad_encoding(tmp_path):
    assert "no such domain file" in input_error(load_domain, tmp_path / "nope.circa")
    bad = tmp_path / "latin1.circa"
    bad.write_bytes(b"EVENT a\n  POSTCONDS: ((caf\xe9 T))\n")
    assert "not valid UTF-8" in file_error(str(bad), 2, 19)
    input_error(load_domain, tmp_path)


def test_errors_render_from_load_domain_with_caret(tmp_path):
    path = tmp_path / "x.circa"
    path.write_text("FEATURES\n  light: T nil\nEVENT a\n  POSTCONDS: ((light on))\n", encoding="utf-8")
    lines = file_error(str(path), 4, 22).splitlines()
    assert lines[1] == "    POSTCONDS: ((light on))"
    assert lines[2] == "  " + " " * 21 + "^^"
    assert os.fspath(path) in lines[0]


def test_keywords_may_name_things_where_no_keyword_fits():
    domain = parse_domain("FEATURES\n action: not preconds\nEVENT event PRECONDS: ((action not)) "
                          "POSTCONDS: ((action preconds))\nACTION goals POSTCONDS: ((action not)) "
                          "WORST-CASE-EXEC-TIME: 1", "m.circa")
    assert domain.feature("action").values == ("not", "preconds")
    assert domain.transition("event").kind is Kind.EVENT
    assert domain.transition("goals").kind is Kind.ACTION
    # a block keyword cannot be a declared value: said so
    parse_error("FEATURES\n action: event goals\nEVENT e POSTCONDS: ((action event))", 2, 2,
                "feature action has an empty domain: event is a keyword, not a value")


def test_windows_line_endings(tmp_path):
    path = tmp_path / "crlf.circa"
    path.write_bytes(b"FEATURES\r\n  light: T nil\r\nEVENT a\r\n  POSTCONDS: ((light on))\r\n")
    text = file_error(str(path), 4, 22)
    assert text.split("\n")[1] == "    POSTCONDS: ((light on))"
    path.write_bytes(b"FEATURES\r\n  light: T nil\r\nEVENT a\r\n  POSTCONDS: ((light T))\r\n")
    assert load_domain(str(path)).feature("light").values == ("T", "nil")


def test_control_characters_are_shown_safely():
    text = parse_error("EVENT a\x1b[2J POSTCONDS: ((x T))", 1, 8, "U+001B")
    assert "\x1b" not in text and "\ufffd" in text


def test_two_values_without_one_of_and_multiline_features():
    parse_error("EVENT a PRECONDS: ((x a b)) POSTCONDS: ((x a))", 1, 25,
                "found 'b' where a closing parenthesis was expected", "write (x (ONE-OF a b))")
    domain = parse_domain("FEATURES\n  pos: over-button\n       over-box ;; more\n       over-table\n  flag: T nil\n"
                          "EVENT a POSTCONDS: ((pos over-table))", "m.circa")
    assert domain.feature("pos").values == ("over-button", "over-box", "over-table")
    assert domain.feature("flag").values == ("T", "nil")


