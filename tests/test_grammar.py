"""The domain language (INTERFACE.md section 1): parsing, the model it
builds, and every check with its file:line:col."""

from __future__ import annotations

import os
from fractions import Fraction
from pathlib import Path

import pytest

from circa_verify.language.errors import InputError
from circa_verify.language.grammar import grammar_text, load_domain, parse_domain
from circa_verify.model import BOOLEAN_VALUES, Kind, Outcome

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
    path = str(DATA / "bad-syntax.circa")
    with pytest.raises(InputError) as caught:
        load_domain(path)
    text = located(caught.value, path, 3, 3)
    assert "found POSTCONDS where a closing parenthesis was expected" in text
    assert "the '(' at line 2, column 13 is not closed" in text
    # source line and caret
    assert "  POSTCONDS: ((light T))" in text and "\n    ^^^^^^^^^" in text


#: (domain text, line, column, fragments of the message) of each syntax error
SYNTAX_ERRORS = [
    pytest.param("EVENT x\n PRECONDS: ((a %))", 2, 16,
                 ("found the character '%'", "a name"), id="unexpected-character"),
    pytest.param("EVENT x\n PRECONDS: ((a b)", 2, 18,
                 ("found the end of the file where a closing parenthesis",), id="unexpected-end-of-file"),
    pytest.param("EVENT\n  PRECONDS: ((a b))", 2, 3,
                 ("found PRECONDS where a name was expected",), id="missing-transition-name"),
    pytest.param("hello world", 1, 1, ("found 'hello'", "a new block (DOMAIN, FEATURES"), id="garbage-at-top-level"),
    pytest.param("EVENT a\x00", 1, 8, ("U+0000",), id="nul-byte-is-a-located-error"),
    pytest.param("TEMPORAL a POSTCONDS: ((x T)) MIN-DELAY: soon", 1, 42,
                 ("where a number was expected",), id="malformed-time-text"),
]


@pytest.mark.parametrize("text, line, column, fragments", SYNTAX_ERRORS)
def test_syntax_error_is_located(text, line, column, fragments):
    parse_error(text, line, column, *fragments)


# -- semantic checks ------------------------------------------------------------------


def test_conformance_bad_temporal_reports_the_temporal_line():
    path = str(DATA / "bad-temporal.circa")
    with pytest.raises(InputError) as caught:
        load_domain(path)
    text = located(caught.value, path, 6, 1)
    assert "TEMPORAL burn-out has no MIN-DELAY" in text
    assert "hint:" in text


#: (domain text, line, column, fragments of the message) of each error found in the text
DOMAIN_ERRORS = [
    pytest.param("FEATURES\n light: T nil\nEVENT a POSTCONDS: ((lihgt T))", 3, 22,
                 ("no feature lihgt (did you mean light?)",), id="unknown-feature-did-you-mean"),
    pytest.param("FEATURES\n light: T nil\nEVENT a PRECONDS: ((zzz T)) POSTCONDS: ((light T))", 3, 21,
                 ("no feature zzz", "hint: the features that exist: light"), id="unknown-feature-lists-features"),
    pytest.param("FEATURES\n mode: cruise insertion\nEVENT a POSTCONDS: ((mode insertoin))", 3, 27,
                 ("mode has no value insertoin (did you mean insertion?)",), id="unknown-value-did-you-mean"),
    pytest.param("FEATURES\n light: T nil\nINITIAL ((light maybe))\nEVENT a POSTCONDS: ((light T))", 3, 17,
                 ("light has no value maybe", "T, nil"), id="unknown-value-in-initial-and-goals-1"),
    pytest.param("FEATURES\n light: T nil\nGOALS ((lite T))\nEVENT a POSTCONDS: ((light T))", 3, 9,
                 ("no feature lite (did you mean light?)",), id="unknown-value-in-initial-and-goals-2"),
    pytest.param("EVENT light_on POSTCONDS: ((x T))\nEVENT Light-On POSTCONDS: ((x nil))", 2, 7,
                 ("a second transition named light-on", "the first is at line 1"),
                 id="duplicate-transition-names-case-insensitive"),
    pytest.param("FEATURES\n a: x y\n A: z\nEVENT e POSTCONDS: ((a x))", 3, 2,
                 ("feature a is declared twice",), id="duplicate-feature-and-value-1"),
    pytest.param("FEATURES\n a: x y X\nEVENT e POSTCONDS: ((a x))", 2, 9,
                 ("value x is listed twice for feature a",), id="duplicate-feature-and-value-2"),
    pytest.param("FEATURES\n light:\nEVENT a POSTCONDS: ((light T))", 2, 2,
                 ("feature light has an empty domain",), id="empty-feature-domain"),
    pytest.param("INITIAL ((x T))\nINITIAL ((x nil))\nEVENT a POSTCONDS: ((x T))", 2, 1,
                 ("a second INITIAL block", "the first is at line 1"), id="duplicate-blocks"),
    pytest.param("", 1, 1, ("the domain defines no transitions",), id="no-transitions-1"),
    pytest.param(";; just a comment\nFEATURES\n x: T nil\n", 1, 1, ("defines no transitions",), id="no-transitions-2"),
    pytest.param("FEATURES x: T nil\nACTION a\n  PRECONDS: ((x T))\n  WORST-CASE-EXEC-TIME: 1", 2, 1,
                 ("ACTION a has no POSTCONDS",), id="missing-postconds"),
    pytest.param("EVENT a\n POSTCONDS: ((x T))\n POSTCONDS: ((x nil))", 3, 2,
                 ("EVENT a has a second POSTCONDS",), id="duplicate-field"),
    pytest.param("TEMPORAL r POSTCONDS: ((x T)) MIN-DELAY: 1\nMAX-DELAY: 2", 2, 1,
                 ("hint: a transition that surely fires by MAX-DELAY is a RELIABLE-TEMPORAL",),
                 id="temporal-max-delay-hint-names-reliable-temporal"),
    pytest.param("RELIABLE-TEMPORAL r POSTCONDS: ((x T))\n  MIN-DELAY: 61 [seconds]\n  MAX-DELAY: 1 [minutes]", 3, 17,
                 ("unknown time unit [minutes]",), id="min-delay-above-max-delay-1"),
    pytest.param("RELIABLE-TEMPORAL r POSTCONDS: ((x T))\n  MIN-DELAY: 61 [seconds]\n  MAX-DELAY: 60000 [ms]", 2, 14,
                 ("MIN-DELAY of r is greater than its MAX-DELAY",), id="min-delay-above-max-delay-2"),
    pytest.param("RELIABLE-TEMPORAL r POSTCONDS: ((x T))\n MIN-DELAY: 0\n MAX-DELAY: 0", 3, 13,
                 ("MAX-DELAY of r must be greater than 0",), id="max-delay-must-be-positive"),
    pytest.param("ACTION a POSTCONDS: ((x T))\n WORST-CASE-EXEC-TIME: 0.000 [ms]", 2, 24,
                 ("WORST-CASE-EXEC-TIME of a must be greater than 0",), id="wcet-must-be-positive"),
    pytest.param("TEMPORAL t POSTCONDS: ((x T))\n MIN-DELAY: -1", 2, 13,
                 ("MIN-DELAY cannot be negative: -1",), id="negative-time"),
    pytest.param("ACTION a POSTCONDS: ((x T)) WORST-CASE-EXEC-TIME: 5 [msec]", 1, 54,
                 ("unknown time unit [msec]", "did you mean"), id="unknown-unit-did-you-mean-1"),
    pytest.param("ACTION a POSTCONDS: ((x T)) WORST-CASE-EXEC-TIME: 5 [fortnights]", 1, 54,
                 ("unknown time unit [fortnights]", "units:"), id="unknown-unit-did-you-mean-2"),
    pytest.param("EVENT a POSTCONDS: ((x T) (x nil))", 1, 27,
                 ("x is assigned twice in one outcome of a",), id="postcondition-forms-1"),
    pytest.param("EVENT a POSTCONDS: ((NOT (x T)))", 1, 21,
                 ("a postcondition assigns one value",), id="postcondition-forms-2"),
    pytest.param("EVENT a POSTCONDS: ((x (ONE-OF T nil)))", 1, 21,
                 ("a postcondition assigns one value",), id="postcondition-forms-3"),
    pytest.param("EVENT a PRECONDS: ((x T) (x nil)) POSTCONDS: ((x T))", 1, 26,
                 ("(x nil) contradicts an earlier literal on x: the PRECONDS of a can never hold",),
                 id="contradictions-and-empty-literals-1"),
    pytest.param("FEATURES\n x: T nil\nINITIAL ((NOT (x (ONE-OF T nil))))\nEVENT a POSTCONDS: ((x T))", 3, 10,
                 ("excludes every value of x: INITIAL can never hold",), id="contradictions-and-empty-literals-2"),
    pytest.param("EVENT a PRECONDS: ((x (ONE-OF T T))) POSTCONDS: ((x T))", 1, 33,
                 ("value T is listed twice",), id="contradictions-and-empty-literals-3"),
    pytest.param("EVNT a POSTCONDS: ((x T))", 1, 1,
                 ("found 'EVNT' where a new block", "hint: did you mean EVENT?"),
                 id="syntax-hints-for-common-slips-1"),
    pytest.param("EVENT a PRECONDITIONS: ((x T)) POSTCONDS: ((x T))", 1, 9,
                 ("hint: did you mean PRECONDS?",), id="syntax-hints-for-common-slips-2"),
    pytest.param("EVENT a POSTCONDS: ((x T))\nTEMPORL b POSTCONDS: ((failure T)) MIN-DELAY: 3", 2, 1,
                 ("'TEMPORL' is not a keyword", "hint: did you mean TEMPORAL?"), id="syntax-hints-for-common-slips-3"),
    pytest.param("TEMPORAL a POSTCONDS: ((x T))\n MIN-DELAY: 30 seconds", 2, 16,
                 ("hint: write the unit in brackets: 30 [seconds]",), id="syntax-hints-for-common-slips-4"),
    pytest.param("EVENT a PRECONDS: (NOT (x T)) POSTCONDS: ((x T))", 1, 20,
                 ("found NOT where an opening parenthesis '(' (a literal) was expected",),
                 id="syntax-hints-for-common-slips-5"),
    pytest.param("FEATURES\n emergency T nil\nEVENT a POSTCONDS: ((emergency T))", 2, 2,
                 ("hint: a feature is declared as  name: value value",), id="syntax-hints-for-common-slips-6"),
    pytest.param("EVENT a PRECONDS: ((x ONE-OF a b)) POSTCONDS: ((x T))", 1, 23,
                 ("found ONE-OF where a name was expected",), id="syntax-hints-for-common-slips-7"),
    pytest.param("EVENT flip\n  POSTCONDS: ((ONE-OF ((mode a)) ((mode b))))", 2, 16,
                 ("ONE-OF of outcomes inside a list of literals",
                  "hint: several outcomes replace the whole list",
                  "POSTCONDS: (ONE-OF ((f v)) ((f w)))"),
                 id="syntax-hints-for-common-slips-8"),
    pytest.param("EVENT flip POSTCONDS: (( one_of ((m a))))", 1, 26,
                 ("ONE-OF of outcomes inside a list",), id="syntax-hints-for-common-slips-9"),
    pytest.param("EVENT a ;; (not this one\n  PRECONDS: ((x T)\n  POSTCONDS: ((x nil))", 3, 3,
                 ("found POSTCONDS where a closing parenthesis was expected",
                  "the '(' at line 2, column 13 is not closed"),
                 id="unclosed-paren-hint-skips-comments-1"),
    pytest.param("TEMPORAL a POSTCONDS: ((x T)) MIN-DELAY: 30 40", 1, 45,
                 ("found the number 40 where",), id="unclosed-paren-hint-skips-comments-2"),
]


@pytest.mark.parametrize("text, line, column, fragments", DOMAIN_ERRORS)
def test_domain_error_is_located(text, line, column, fragments):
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
    with pytest.raises(InputError) as caught:
        load_domain(str(tmp_path / "nope.circa"))
    assert "no such domain file" in str(caught.value)
    bad = tmp_path / "latin1.circa"
    bad.write_bytes(b"EVENT a\n  POSTCONDS: ((caf\xe9 T))\n")
    with pytest.raises(InputError) as caught:
        load_domain(str(bad))
    located(caught.value, str(bad), 2, 19)
    assert "not valid UTF-8" in str(caught.value)
    with pytest.raises(InputError):
        load_domain(str(tmp_path))


def test_errors_render_from_load_domain_with_caret(tmp_path):
    path = tmp_path / "x.circa"
    path.write_text("FEATURES\n  light: T nil\nEVENT a\n  POSTCONDS: ((light on))\n", encoding="utf-8")
    with pytest.raises(InputError) as caught:
        load_domain(str(path))
    lines = located(caught.value, str(path), 4, 22).splitlines()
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
    with pytest.raises(InputError) as caught:
        load_domain(str(path))
    text = located(caught.value, str(path), 4, 22)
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


