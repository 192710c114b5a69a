"""The lint summary (INTERFACE.md section 3): what a user checks first."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import pytest

from casebook import assert_mentions
from circa_verify.cli import main
from circa_verify.language.errors import InputError
from circa_verify.language.grammar import parse_domain
from circa_verify.language.lint import count_initial_states, lint_domain, lint_file, render_lint

DATA = Path(__file__).parent / "cases"


def test_figure2_domain_summary():
    path = str(DATA / "fig2.circa")
    report = lint_file(path)
    assert report.plan is None and report.states == 4 and report.initial_states == 4
    text = render_lint(report)
    assert f"({path})" in text.splitlines()[0]
    assert_mentions(text, "features: 3 (inferred from use)", "part-in-gripper : T nil  boolean  (inferred)",
                    "robot-position  : over-button  (inferred)",
                    "states: 4; initial: 4 (no INITIAL: every state is initial)",
                    "transitions: 3 (1 event, 1 temporal, 0 reliable temporals, 1 action)",
                    "emergency-failure  delay [30 s, inf)", "pre (emergency T) -> failure",
                    "push-emergency-button  worst-case exec time 2 s", "goals: none")


def test_declared_domain_summary_counts_initial_states():
    report = lint_file(str(DATA / "puma-interface.circa"))
    # 2 * 4 * 3 * 4 * 2 states; INITIAL fixes emergency and part-in-gripper
    assert report.states == 192 and report.initial_states == 32
    text = render_lint(report)
    assert text.splitlines()[0].startswith("domain puma (")
    assert "features: 5 (declared)" in text and "(inferred)" not in text
    assert_mentions(text, "robot-position  : over-button over-conveyor over-box over-table",
                    "states: 192; initial: 32 satisfy INITIAL (AND (emergency nil) (part-in-gripper nil))",
                    "goals: (part-in-box T)", "grab                   worst-case exec time 500 ms",
                    "(ONE-OF ((part-in-gripper square)) ((part-in-gripper triangle)))")


def test_reliable_temporal_bounds_shown():
    text = render_lint(lint_file(str(DATA / "iru.circa")))
    assert_mentions(text, "iru-warms  delay [5 s, 8 s]",
                    "transitions: 4 (0 events, 2 temporals, 1 reliable temporal, 1 action)",
                    "initial: 1 satisfy INITIAL")


def test_plan_summary_rules_and_bounds():
    path = str(DATA / "puma-interface.yaml")
    report = lint_file(path)
    assert [t.response for t in report.timings] == [Fraction(7), Fraction(9), Fraction(25, 2)]
    assert report.loop == (0, 1, 0, 2)
    text = render_lint(report)
    assert text.splitlines()[0] == f"plan {path}"
    assert_mentions(text, "0: (AND (emergency T) (part-in-gripper nil)) -> push-emergency-button",
                    "runtime 2.5 s, max separation 4.5 s, R 7 s (max separation + runtime)",
                    "runtime 1 s, max separation 8 s, R 9 s (max separation + runtime)",
                    "runtime 2 s, max separation 8 s, R 12.5 s (stated in the plan)", "loop: [0, 1, 0, 2]\n",
                    "test time: 500 ms")
    assert "engine: zone" in text and "certificate: ../proofs/puma.cert.json" in text


def test_figure2_plan_summary_defaults():
    text = render_lint(lint_file(str(DATA / "fig2.yaml")))
    assert_mentions(text, "0: (AND (emergency T) (part-in-gripper nil)) -> push-emergency-button", "R 4 s",
                    "loop: [0] (default: each rule once)")
    assert "engine: latency (default)" in text and "certificate: none named" in text


def test_tight_response_is_exact():
    text = render_lint(lint_file(str(DATA / "emergency-tight.yaml")))
    assert "R 29.999 s (stated in the plan)" in text


def test_plan_without_controller(tmp_path):
    (tmp_path / "d.circa").write_text((DATA / "fig2.circa").read_text(encoding="utf-8"), encoding="utf-8")
    (tmp_path / "p.yml").write_text("domain: d.circa\n", encoding="utf-8")
    text = render_lint(lint_file(str(tmp_path / "p.yml")))
    assert "controller: none (verification synthesizes one first)" in text


def test_lint_rejects_other_suffixes_and_reports_bad_files(tmp_path):
    other = tmp_path / "notes.txt"
    other.write_text("hello", encoding="utf-8")
    with pytest.raises(InputError) as caught:
        lint_file(str(other))
    assert "not a domain (.circa) or plan (.yaml, .yml) file" in str(caught.value)
    with pytest.raises(InputError) as caught:
        lint_file(str(DATA / "bad-temporal.circa"))
    assert str(caught.value).startswith(f"{DATA / 'bad-temporal.circa'}:6:1: error:")


def test_initial_count_intersects_literals_per_feature():
    domain = parse_domain(
        "FEATURES\n a: x y z\n b: T nil\nINITIAL ((NOT (a x)) (a (ONE-OF x y z)))\nEVENT e POSTCONDS: ((b T))",
        "m.circa")
    assert count_initial_states(domain) == 2 * 2


def test_unused_features_and_idle_actions_are_pointed_out():
    report = lint_file(str(DATA / "puma-interface.yaml"))
    assert report.unused_features == () and report.idle_actions == ()
    domain_report = lint_file(str(DATA / "handover.circa"))
    assert domain_report.unused_features == ()
    plan_text = render_lint(lint_file(str(DATA / "handover-split.yaml")))
    assert "actions no rule does: ack" in plan_text
    domain = parse_domain("FEATURES\n a: T nil\n spare: x y z\nEVENT e POSTCONDS: ((a T))", "m.circa")
    report = lint_domain(domain)
    assert report.unused_features == ("spare",) and report.states == 6
    assert "spare : x y z  (unused: no transition mentions it)" in render_lint(report)


def test_inferred_feature_close_to_another_is_a_warning(tmp_path, capsys):
    """Without FEATURES a misspelt name makes a new feature, not an error:
    lint says so, located, and still exits 0 (the file is valid)."""
    domain = tmp_path / "typo.circa"
    domain.write_text("EVENT alert\n  PRECONDS: ((emergency nil))\n  POSTCONDS: ((emergncy T))\n"
                      "EVENT valve-2-opens\n  PRECONDS: ((valve-1 T))\n  POSTCONDS: ((valve-2 T))\n")
    assert main(["lint", str(domain)]) == 0
    out = capsys.readouterr().out
    assert f"{domain}:3:16: warning: feature emergncy is inferred and close to emergency" in out
    assert "valve-2 is inferred" not in out           # numbered features differ on purpose
    declared = tmp_path / "declared.circa"
    declared.write_text("FEATURES\n  emergency: T nil\n" + domain.read_text().split("EVENT valve")[0])
    assert main(["lint", str(declared)]) == 2         # declared features make it an error
    assert "did you mean emergency?" in capsys.readouterr().err


def test_lint_json_and_one_bad_file_among_several(tmp_path, capsys):
    models = Path(__file__).resolve().parent.parent / "models"
    assert main(["lint", str(models / "cassini.yaml"), "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["states"] == 144 and len(data["transitions"]) == 12
    rules = data["plan"]["rules"]
    assert [Fraction(r["response"]) for r in rules] == [Fraction("7.55"), Fraction("7.55"), Fraction("6.05"),
                                                        Fraction("6.55")]
    # in JSON a bad file is an entry too, located
    bad = tmp_path / "bad.circa"
    bad.write_text("EVENT e\n  POSTCONDS: ((x T)\n")
    assert main(["lint", str(bad), str(models / "puma.circa"), "--format", "json"]) == 2
    entries = json.loads(capsys.readouterr().out)
    assert [e["file"] for e in entries] == [str(bad), str(models / "puma.circa")]
    assert entries[0]["location"]["file"] == str(bad) and "error" in entries[0]
    # a bad file is reported and the others still summarized; exit 2
    assert main(["lint", str(tmp_path / "missing.circa"), str(models / "puma.circa")]) == 2
    captured = capsys.readouterr()
    assert "missing.circa" in captured.err and "domain puma" in captured.out
