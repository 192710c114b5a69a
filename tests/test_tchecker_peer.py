"""TChecker as a peer (issue 13, item 5): every case with a zone verdict
(the conformance cases among them) and a few hundred random plans are
exported, in both encodings, and ``tck-reach`` must find a ``failure``
location reachable exactly when the zone engine reports a violation
(SEMANTICS.md section 3: safe iff neither FAILURE nor an ambiguous state is
reachable).

``tck-reach`` is looked for at ``../shared/tools/tchecker/tck-reach``
beside the checkout (where CI has it), or where ``CIRCA_TCK_REACH`` says;
without it these tests skip, saying where they looked. Nothing else in the
suite needs it.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from circa_verify import api
from circa_verify.exporters.tchecker import export_tchecker
from circa_verify.language.families import alarms_min_whole_deadline, load_member
from circa_verify.language.plan import load_plan

sys.path.insert(0, str(Path(__file__).parent))
import random_plans  # noqa: E402
from casebook import ZONE  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from alarms_tchecker import alarms_tchecker_model  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
TCK_REACH = Path(os.environ.get("CIRCA_TCK_REACH") or ROOT.parent / "shared" / "tools" / "tchecker" / "tck-reach")

pytestmark = pytest.mark.skipif(not TCK_REACH.is_file(), reason=f"tck-reach not found at {TCK_REACH} "
                                                                "(set CIRCA_TCK_REACH to its path)")

ENCODINGS = ("symbolic", "states")


def failure_reachable(model_text: str, tmp_path: Path) -> bool:
    """``tck-reach -a covreach -l failure``'s answer for the model."""
    path = tmp_path / "model.tck"
    path.write_text(model_text, encoding="utf-8")
    run = subprocess.run([str(TCK_REACH), "-a", "covreach", "-l", "failure", str(path)],
                         capture_output=True, text=True, timeout=120)
    answers = [line.split() for line in run.stdout.splitlines() if line.startswith("REACHABLE ")]
    if run.returncode != 0 or len(answers) != 1 or answers[0][1] not in ("true", "false"):
        raise AssertionError(f"tck-reach did not answer (exit {run.returncode}):\n{run.stdout}\n{run.stderr}")
    return answers[0][1] == "true"


def zone_violated(plan) -> bool:
    return not api.verify(plan, engine="zone", evidence=False).verified


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("name", sorted(ZONE))
def test_tck_reach_agrees_with_the_zone_engine_on_every_case(name, encoding, case, tmp_path):
    plan = case(name)
    assert failure_reachable(export_tchecker(plan, encoding), tmp_path) is zone_violated(plan)


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("n", [2, 3, 4])
def test_tck_reach_finds_the_alarms_threshold(n, encoding, tmp_path):
    """Both sides of the exact threshold of the alarms family: the largest
    failing whole deadline fails, one second more verifies."""
    verifies = alarms_min_whole_deadline(n)
    assert failure_reachable(export_tchecker(load_member("alarms", n, verifies), encoding), tmp_path) is False
    assert failure_reachable(export_tchecker(load_member("alarms", n, verifies - 1), encoding), tmp_path) is True


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_the_compositional_alarms_model_agrees_with_the_zone_engine(n, tmp_path):
    """``benchmarks/alarms_tchecker.py``, the hand-written peer of issue 13
    (one process per alarm, the controller as a process), is the automaton
    of section 3: on both sides of the threshold its answer is the zone
    engine's."""
    verifies = alarms_min_whole_deadline(n)
    for deadline in (verifies - 1, verifies):
        plan = load_member("alarms", n, deadline)
        assert failure_reachable(alarms_tchecker_model(n, deadline), tmp_path) is zone_violated(plan), deadline


LATE_GHOST = """\
;; A ghost created late in its rule's episode has little time left (z := y).
FEATURES
  f: a b c done
INITIAL ((f a))
TEMPORAL drift
  PRECONDS: ((f a))
  POSTCONDS: ((f b))
  MIN-DELAY: 1 [seconds]
TEMPORAL decay
  PRECONDS: ((f b))
  POSTCONDS: ((f c))
  MIN-DELAY: 1.5 [seconds]
ACTION settle
  PRECONDS: ((f (ONE-OF a b)))
  POSTCONDS: ((f done))
  WORST-CASE-EXEC-TIME: 1 [seconds]
"""


def test_a_ghost_keeps_the_time_its_episode_has_used(tmp_path):
    """``drift`` leaves the rule's region no sooner than 1 s into its
    episode (R = 2 s), so a ghost then lands within 1 s, before ``decay``
    (1.5 s) makes it inappropriate: safe, as the zone engine says (the
    latency bounds are pessimistic here). The symbolic export copies
    ``z := y`` in ``Y``'s edge after ``Z``'s edge cleared ``z``, relying on
    TChecker applying a synchronisation's updates in the order it lists
    them: listed the other way round, the ghost gets a fresh ``R`` and
    ``tck-reach`` finds the inappropriate landing."""
    (tmp_path / "late-ghost.circa").write_text(LATE_GHOST, encoding="utf-8")
    (tmp_path / "late-ghost.yaml").write_text("domain: late-ghost.circa\ncontroller:\n  - when: {f: a}\n"
                                               "    do: settle\n", encoding="utf-8")
    plan = load_plan(tmp_path / "late-ghost.yaml")
    assert not zone_violated(plan)
    text = export_tchecker(plan)
    assert failure_reachable(text, tmp_path) is False
    reversed_order = re.sub(r"^(sync:W@\w+(?::M_\w+@\w+)*)(:Z@\w+)(:Y@\w+)$", r"\1\3\2", text, flags=re.M)
    assert reversed_order != text and failure_reachable(reversed_order, tmp_path) is True


TIMES = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2), Fraction(3)]
WCETS = [Fraction(1, 2), Fraction(1)]


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(plan=random_plans.plans(times=TIMES, wcets=WCETS, max_features=3, max_transitions=4, failure_one_in=4,
                          need_temporal=True, precondition_tests=True, max_cubes=2))
def test_tck_reach_agrees_with_the_zone_engine_on_random_plans(plan, tmp_path):
    violated = zone_violated(plan)
    for encoding in ENCODINGS:
        assert failure_reachable(export_tchecker(plan, encoding), tmp_path) is violated, encoding
