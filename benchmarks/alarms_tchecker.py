"""A compositional TChecker model of the alarms family, written by hand
(issue 13, items 2 and 3): the peer that the zone engine and the exports are
measured against.

``circa_verify.language.families.alarms(n, deadline)`` is ``n`` alarms that
ring once (``off -> on``), each missed (to FAILURE) ``deadline`` after it
rang, each answered by its own action (``on -> handled``, WCET ``wcet``), and
a controller whose rule ``k`` serves alarm ``k`` while it is the
lowest-numbered alarm on, every rule with ``R = (n + 1) * (test_time + wcet)``.
This module writes the closed loop of SEMANTICS.md section 3 for that plan as
a network of small processes, the way one would write it for TChecker by
hand, instead of deriving it from the plan (:mod:`circa_verify.exporters`
does that):

- process ``A<k>`` per alarm: locations ``off``, ``on``, ``handled`` and
  ``failure``; its own clock ``x<k>`` (the clock of ``alarm-k-missed``, reset
  when the alarm rings, the only way that transition becomes enabled), the
  guard ``x<k> >= deadline`` on its ``miss`` edge; the integer ``alarm[k-1]``
  mirrors its location (0 off, 1 on, 2 handled) for the controller's guards;
- process ``C``, the controller, with the integers ``rule`` (``rule(s)``, the
  lowest alarm on, ``n`` for none) and ``ghost`` (the pending ghost's rule,
  ``n`` for none), and the episode clocks ``y`` and ``z``: location ``idle``
  (no rule applies), ``serving`` (a rule applies, no ghost; ``y <= R``) and
  ``ghost`` (a ghost is pending; ``y <= R`` and ``z <= R``: a rule always
  applies there, see below).

Section 3's edges, for this family:

1. ``alarm-k-rings`` (an event: no clock of its own, ``x<k>`` resets since
   ``alarm-k-missed`` becomes enabled). The rule changes iff no rule applied
   or ``k < rule``: then ``y := 0``, and from ``serving`` there are two
   edges, one keeping no ghost and one creating the ghost of the old rule
   (``z := y`` before ``y := 0``). From ``ghost`` the ghost is kept. For
   ``k > rule`` nothing of the controller changes.
   ``alarm-k-missed`` (temporal, ``dmin = deadline``): to FAILURE.
2. The current action ``answer-k`` of rule ``k`` (only from ``serving``):
   alarm ``k`` is handled, ``y := 0``, and the rule becomes the lowest alarm
   above ``k`` that is on (one edge per candidate, its guard saying which)
   or none (to ``idle``).
3. The ghost ``answer-g`` (only from ``ghost``): alarm ``g`` is handled and
   the ghost is gone. ``y`` resets iff the rule changes, and here it never
   does: a ghost of ``g`` arises only when a lower alarm rings, that alarm
   stays on while the ghost is pending (no action fires then), so it is
   still the rule after the landing; for the same reason a rule applies in
   every state with a pending ghost.

An action whose precondition (``alarm-k on``) is false goes to FAILURE: the
``answer`` edges of ``A<k>`` from ``off`` and ``handled`` (never reachable
in this family, kept because section 3 has them).

The automaton is section 3's up to the encoding of the clock roles (a copy
``z := y``, which section 3 allows) and the transition clocks ``x_t`` of the
answered alarms, which live in their process and are reset only when read
again. The test ``tests/test_tchecker_peer.py`` checks that ``tck-reach``'s
answer on it equals the zone engine's on both sides of the threshold.

    python benchmarks/alarms_tchecker.py N DEADLINE [-o FILE]
    # then: ../shared/tools/tchecker/tck-reach -a covreach -l failure FILE
"""

from __future__ import annotations

import argparse
import sys
from fractions import Fraction
from math import lcm
from pathlib import Path

__all__ = ["alarms_tchecker_model"]

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from circa_verify.language.families import ALARM_WCET  # noqa: E402


def _ticks(seconds: Fraction, scale: int) -> int:
    value = seconds * scale
    if value.denominator != 1:
        raise ValueError(f"{seconds} s is not a whole number of ticks of 1/{scale} s")
    return int(value)


def alarms_tchecker_model(n: int, deadline: int | Fraction, *, wcet: int | Fraction = ALARM_WCET,
                          test_time: int | Fraction = 0) -> str:
    """The TChecker text of the closed loop of ``alarms(n, deadline)``
    (module docstring); ``failure`` labels FAILURE.

    >>> text = alarms_tchecker_model(2, 10)
    >>> "process:A2" in text, "location:C:ghost{invariant: y<=3 && z<=3}" in text
    (True, True)
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be a positive int, not {n!r}")
    deadline_s, wcet_s, test_s = Fraction(deadline), Fraction(wcet), Fraction(test_time)
    if deadline_s <= 0 or wcet_s <= 0 or test_s < 0:
        raise ValueError("deadline and wcet must be positive, test_time not negative")
    response = (n + 1) * (test_s + wcet_s)
    scale = lcm(deadline_s.denominator, response.denominator)
    d, r = _ticks(deadline_s, scale), _ticks(response, scale)
    none = n
    lines = [
        f"# The alarms family, n = {n}, deadline {deadline_s} s, R = {response} s: a compositional model",
        "# written by hand (benchmarks/alarms_tchecker.py). Times in ticks of 1/%d s." % scale,
        "# Safe iff no location labelled 'failure' is reachable.",
        f"system:alarms_{n}",
        "",
        f"# alarm[k-1]: 0 off, 1 on, 2 handled; rule, ghost: 0-based rule index, {none} for none",
        f"int:{n}:0:2:0:alarm",
        f"int:1:0:{none}:{none}:rule",
        f"int:1:0:{none}:{none}:ghost",
        "clock:1:y",
        "clock:1:z",
    ]
    lines += [f"clock:1:x{k}" for k in range(1, n + 1)]
    lines.append("")
    for k in range(1, n + 1):
        lines += [f"event:ring{k}", f"event:miss{k}", f"event:answer{k}", f"event:ghost{k}"]
    # the alarms
    for k in range(1, n + 1):
        a, v = f"A{k}", f"alarm[{k - 1}]"
        lines += [
            "",
            f"# alarm {k}: its missed-deadline clock x{k} starts when it rings",
            f"process:{a}",
            f"location:{a}:off{{initial:}}",
            f"location:{a}:on{{}}",
            f"location:{a}:handled{{}}",
            f"location:{a}:failure{{labels: failure}}",
            f"edge:{a}:off:on:ring{k}{{do: x{k}=0; {v}=1}}",
            f"edge:{a}:on:failure:miss{k}{{provided: x{k}>={d}}}",
        ]
        for action in (f"answer{k}", f"ghost{k}"):
            lines.append(f"edge:{a}:on:handled:{action}{{do: {v}=2}}")
            lines += [f"edge:{a}:{source}:failure:{action}{{}}" for source in ("off", "handled")]
    # the controller
    lines += [
        "",
        "# the controller: rule = the lowest alarm on; y the episode of the rule, z the ghost's",
        "process:C",
        "location:C:idle{initial:}",
        f"location:C:serving{{invariant: y<={r}}}",
        f"location:C:ghost{{invariant: y<={r} && z<={r}}}",
    ]
    for k in range(1, n + 1):
        i = k - 1  # rule index of alarm k
        lines += [
            f"# alarm {k} rings: the rule becomes {i} iff no rule applied or a higher alarm was served",
            f"edge:C:idle:serving:ring{k}{{do: y=0; rule={i}}}",
            f"edge:C:serving:serving:ring{k}{{provided: rule>{i} : do: y=0; rule={i}}}",
            f"edge:C:serving:ghost:ring{k}{{provided: rule>{i} : do: z=y; y=0; ghost=rule; rule={i}}}",
            f"edge:C:serving:serving:ring{k}{{provided: rule<{i}}}",
            f"edge:C:ghost:ghost:ring{k}{{provided: rule>{i} : do: y=0; rule={i}}}",
            f"edge:C:ghost:ghost:ring{k}{{provided: rule<{i}}}",
            f"# rule {i} answers alarm {k}: the next rule is the lowest alarm above {k} that is on",
        ]
        for j in range(k + 1, n + 1):
            off = [f"alarm[{m - 1}]!=1" for m in range(k + 1, j)]
            guard = " && ".join([f"rule=={i}", *off, f"alarm[{j - 1}]==1"])
            lines.append(f"edge:C:serving:serving:answer{k}{{provided: {guard} : do: y=0; rule={j - 1}}}")
        guard = " && ".join([f"rule=={i}", *(f"alarm[{m - 1}]!=1" for m in range(k + 1, n + 1))])
        lines.append(f"edge:C:serving:idle:answer{k}{{provided: {guard} : do: y=0; rule={none}}}")
        lines.append(f"# the ghost of rule {i} lands: the rule (a lower alarm, still on) is unchanged")
        lines.append(f"edge:C:ghost:serving:ghost{k}{{provided: ghost=={i} : do: ghost={none}}}")
    lines.append("")
    for k in range(1, n + 1):
        lines += [f"sync:A{k}@ring{k}:C@ring{k}", f"sync:A{k}@answer{k}:C@answer{k}",
                  f"sync:A{k}@ghost{k}:C@ghost{k}"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("n", type=int)
    parser.add_argument("deadline", type=Fraction, help="seconds (D* + 1 = alarms_min_whole_deadline(n) verifies)")
    parser.add_argument("-o", "--output", type=Path, help="write here instead of standard output")
    args = parser.parse_args(argv)
    text = alarms_tchecker_model(args.n, args.deadline)
    if args.output:
        args.output.write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
