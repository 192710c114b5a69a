"""Generators of scaled families of domains and plans, as text.

Benchmarks and tests need members of growing size written in the same
language a user writes (INTERFACE.md sections 1 and 2), so every member goes
through the real parser and plan loader. Each generator returns
``(domain_text, plan_text)``; the plan names its domain as ``{stem}.circa``
and :func:`write_family` writes both files side by side
(:func:`load_member` loads a member without writing files).

Families:

- :func:`alarms` -- the scaling family of issue 4: ``n`` alarms that may each
  ring once (``off -> on -> handled``), each missed ``deadline`` after it
  rang, one answer action per alarm, and a controller that serves the
  lowest-numbered ringing alarm. Every combination of alarm values is
  reachable: ``3**n`` states.
- :func:`alarms_domain_only` -- the same domain with a plan that has no
  controller (the planner synthesizes one; issue 7).
- :func:`puma` / :func:`puma_domain_only` -- the seed's Puma arm
  (``models/puma.circa``) with ``k`` part shapes, ``known`` of which have a
  packing strategy; ``puma(4)`` is the shipped model. Its states grow
  linearly in ``k`` (``96 * k``), while the controller only ever needs the
  known/unknown split: the case Dynamic Abstraction Planning is made for.

Timing of the alarms family (SEMANTICS.md sections 2 and 4). Every answer
has the same runtime ``r = test_time + wcet`` and the loop runs each TAP
once, so every rule has ``R = (n + 1) * r``. The alarm served last, alarm
``n``, meets the longest chain of enabling predecessors: while it is on,
each of the other ``n - 1`` alarms may ring and then be answered, two arcs
each between states where ``alarm-n-missed`` stays enabled, and every node
on the way may be dwelt in for ``R``. The latency bounds therefore verify
the member iff ``deadline > (2n - 1) * R`` (:func:`alarms_latency_threshold`);
the smallest whole-second deadline that verifies is
:func:`alarms_min_whole_deadline`. The exact semantics (section 3) needs as
much: a lower alarm may ring just before alarm ``n``'s answer is due (no
ghost pending), and each such alarm costs alarm ``n`` up to ``R`` of waiting
plus ``R`` for its own answer, after which alarm ``n``'s episode starts
afresh (the zone engine agrees for ``n <= 4``).
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path
from typing import Sequence, Union

from .model import Plan
from .grammar import parse_domain
from .plan import plan_from_text
from .times import decimal_text, parse_time_text

__all__ = [
    "TimeLike",
    "alarms",
    "alarms_domain_only",
    "alarms_latency_threshold",
    "alarms_min_whole_deadline",
    "puma",
    "puma_domain_only",
    "puma_shapes",
    "write_family",
    "write_member",
    "load_member",
    "FAMILIES",
]

#: A time as a generator accepts it: seconds as a number, or text (``"30s"``).
TimeLike = Union[int, Fraction, str]

#: Default WORST-CASE-EXEC-TIME of each answer action in the alarms family.
ALARM_WCET: Fraction = Fraction(1)

_SHAPE_NAMES = ("square", "rectangle", "triangle", "hexagon", "circle", "pentagon", "star", "cross",
                "ellipse", "trapezoid", "rhombus", "octagon")


# ---------------------------------------------------------------- helpers
def _time(value: TimeLike, what: str) -> Fraction:
    """An exact, non-negative time from a number or a string such as ``500ms``."""
    if isinstance(value, bool):
        raise TypeError(f"{what} must be a time, not {value!r}")
    if isinstance(value, str):
        result = parse_time_text(value)
    elif isinstance(value, (int, Fraction)):
        result = Fraction(value)
    else:
        raise TypeError(f"{what} must be an int, a Fraction or a string such as '30s', not {value!r}")
    if result < 0:
        raise ValueError(f"{what} must not be negative: {value!r}")
    return result


def _seconds(value: Fraction) -> str:
    return f"{decimal_text(value)} [seconds]"


def _yaml_time(value: Fraction) -> str:
    return f"{decimal_text(value)}s"


def _check_size(n: int, what: str, least: int = 1) -> None:
    if isinstance(n, bool) or not isinstance(n, int):
        raise TypeError(f"{what} must be an int, not {n!r}")
    if n < least:
        raise ValueError(f"{what} must be at least {least}, not {n}")


# ---------------------------------------------------------------- alarms
def _alarms_domain(n: int, deadline: Fraction, wcet: Fraction) -> str:
    lines = [
        f";; The alarms family, n = {n} (circa_verify.language.families.alarms; issue 4).",
        ";; Each alarm may ring once (off -> on), must be answered (on -> handled)",
        f";; within {decimal_text(deadline)} s of ringing, and is answered by its own action.",
        f";; {n} features of 3 values: {3**n} states, all reachable.",
        f"DOMAIN alarms-{n}",
        "",
        "FEATURES",
    ]
    lines += [f"  alarm-{k}: off on handled" for k in range(1, n + 1)]
    lines.append("")
    lines.append("INITIAL (" + " ".join(f"(alarm-{k} off)" for k in range(1, n + 1)) + ")")
    lines.append("GOALS (" + " ".join(f"(NOT (alarm-{k} on))" for k in range(1, n + 1)) + ")")
    for k in range(1, n + 1):
        lines += [
            "",
            f"EVENT alarm-{k}-rings",
            f"  PRECONDS: ((alarm-{k} off))",
            f"  POSTCONDS: ((alarm-{k} on))",
            f"TEMPORAL alarm-{k}-missed",
            f"  PRECONDS: ((alarm-{k} on))",
            "  POSTCONDS: ((failure T))",
            f"  MIN-DELAY: {_seconds(deadline)}",
            f"ACTION answer-{k}",
            f"  PRECONDS: ((alarm-{k} on))",
            f"  POSTCONDS: ((alarm-{k} handled))",
            f"  WORST-CASE-EXEC-TIME: {_seconds(wcet)}",
        ]
    return "\n".join(lines) + "\n"


def _alarm_times(n: int, deadline: TimeLike, wcet: TimeLike, test_time: TimeLike) -> tuple[Fraction, Fraction, Fraction]:
    """The checked size and times of an alarms model: deadline, wcet and test time in seconds."""
    _check_size(n, "n")
    deadline_s = _time(deadline, "deadline")
    wcet_s = _time(wcet, "wcet")
    test_s = _time(test_time, "test_time")
    if deadline_s <= 0 or wcet_s <= 0:
        raise ValueError("deadline and wcet must be positive")
    return deadline_s, wcet_s, test_s


def alarms(n: int, deadline: TimeLike, *, wcet: TimeLike = ALARM_WCET, test_time: TimeLike = 0,
           stem: str | None = None) -> tuple[str, str]:
    """The alarms family member of size ``n`` with its controller.

    Rule ``k`` (0-based ``k - 1``) tests ``alarm-k`` on and every
    lower-numbered alarm not on, so no two rules overlap and the controller
    serves the lowest-numbered ringing alarm. Each answer takes ``wcet``
    (default 1 s), each test ``test_time`` (default 0), each TAP runs once
    per loop: ``R = (n + 1) * (test_time + wcet)`` for every rule.

    >>> domain, plan = alarms(2, 10)
    >>> "MIN-DELAY: 10 [seconds]" in domain, "do: answer-2" in plan
    (True, True)
    """
    deadline_s, wcet_s, test_s = _alarm_times(n, deadline, wcet, test_time)
    stem = stem or f"alarms-{n}"
    rules = []
    for k in range(1, n + 1):
        tests = [f"alarm-{k}: on"] + [f"alarm-{j}: {{not: on}}" for j in range(1, k)]
        rules.append(f"  - when: {{{', '.join(tests)}}}\n    do: answer-{k}")
    r = test_s + wcet_s
    plan = "\n".join([
        f"# alarms family, n = {n}: serve the lowest-numbered ringing alarm.",
        f"# r = {decimal_text(test_s)} + {decimal_text(wcet_s)} s per TAP, each TAP once: "
        f"R = (n + 1) * r = {decimal_text((n + 1) * r)} s for every rule;",
        f"# the latency bounds verify iff deadline > (2n - 1) * R = {decimal_text(alarms_latency_threshold(n, wcet_s, test_s))} s"
        f" (deadline here: {decimal_text(deadline_s)} s).",
        f"domain: {stem}.circa",
        "controller:",
        *rules,
        "schedule:",
        f"  test-time: {_yaml_time(test_s)}",
        "",
    ])
    return _alarms_domain(n, deadline_s, wcet_s), plan


def alarms_domain_only(n: int, deadline: TimeLike, *, wcet: TimeLike = ALARM_WCET, test_time: TimeLike = 0,
                       stem: str | None = None) -> tuple[str, str]:
    """The alarms domain of size ``n`` and a plan with no controller (the
    planner synthesizes one), keeping the test time."""
    deadline_s, wcet_s, test_s = _alarm_times(n, deadline, wcet, test_time)
    stem = stem or f"alarms-{n}"
    plan = "\n".join([
        f"# alarms family, n = {n}, no controller: circa-verify synthesizes one.",
        f"domain: {stem}.circa",
        "schedule:",
        f"  test-time: {_yaml_time(test_s)}",
        "",
    ])
    return _alarms_domain(n, deadline_s, wcet_s), plan


def alarms_latency_threshold(n: int, wcet: TimeLike = ALARM_WCET, test_time: TimeLike = 0) -> Fraction:
    """``(2n - 1) * (n + 1) * (test_time + wcet)``: the latency bounds verify
    :func:`alarms` ``(n, deadline)`` iff ``deadline`` is strictly above this
    (derived by hand from SEMANTICS.md section 4; see the module docstring).

    >>> alarms_latency_threshold(3)
    Fraction(20, 1)
    """
    _check_size(n, "n")
    r = _time(test_time, "test_time") + _time(wcet, "wcet")
    return (2 * n - 1) * (n + 1) * r


def alarms_min_whole_deadline(n: int, wcet: TimeLike = ALARM_WCET, test_time: TimeLike = 0) -> int:
    """The smallest whole-second deadline the latency bounds verify."""
    return math.floor(alarms_latency_threshold(n, wcet, test_time)) + 1


# ---------------------------------------------------------------- puma
def puma_shapes(k: int) -> tuple[str, ...]:
    """The names of ``k`` part shapes: the seed's first, then numbered ones."""
    _check_size(k, "k")
    names = list(_SHAPE_NAMES[:k])
    names += [f"shape-{j}" for j in range(len(names) + 1, k + 1)]
    return tuple(names)


def _puma_parts(k: int, known: int | None) -> tuple[tuple[str, ...], tuple[str, ...]]:
    shapes = puma_shapes(k)
    count = k // 2 if known is None else known
    if isinstance(count, bool) or not isinstance(count, int) or not 0 <= count <= k:
        raise ValueError(f"known must be an int between 0 and k = {k}, not {known!r}")
    return shapes[:count], shapes[count:]


def _one_of(values: Sequence[str]) -> str:
    return values[0] if len(values) == 1 else "(ONE-OF " + " ".join(values) + ")"


def _puma_domain(k: int, known: tuple[str, ...], unknown: tuple[str, ...]) -> str:
    shapes = known + unknown
    arrivals = "\n".join(
        f"                     ((part-on-conveyor T) (type-of-conveyor-part {s}))" for s in shapes
    ).lstrip()
    text = f""";; The seed's Puma arm with {k} part shapes (circa_verify.language.families.puma):
;; known (a packing strategy exists): {' '.join(known) or '-'}
;; unknown (stacked on the table): {' '.join(unknown) or '-'}
;; See models/puma.circa for the story; 96 * {k} = {96 * k} states.
DOMAIN puma-{k}

FEATURES
  emergency: T nil
  button-pushed: T nil
  part-on-conveyor: T nil
  type-of-conveyor-part: {' '.join(shapes)}
  part-in-gripper: nil known unknown
  robot-position: over-conveyor over-box over-table over-button

INITIAL ((emergency nil) (button-pushed nil) (part-on-conveyor nil)
         (part-in-gripper nil) (robot-position over-conveyor))
GOALS ((emergency nil) (part-on-conveyor nil) (part-in-gripper nil))

EVENT emergency-alert
  PRECONDS: ((emergency nil) (button-pushed nil))
  POSTCONDS: ((emergency T))

TEMPORAL emergency-failure
  PRECONDS: ((emergency T))
  POSTCONDS: ((failure T))
  MIN-DELAY: 30 [seconds]

ACTION push-emergency-button
  PRECONDS: ((part-in-gripper nil))
  POSTCONDS: ((emergency nil) (button-pushed T) (robot-position over-button))
  WORST-CASE-EXEC-TIME: 2.0 [seconds]

EVENT part-arrives
  PRECONDS: ((part-on-conveyor nil))
  POSTCONDS: (ONE-OF {arrivals})

TEMPORAL part-falls-off-conveyor
  PRECONDS: ((part-on-conveyor T))
  POSTCONDS: ((failure T))
  MIN-DELAY: 45 [seconds]
"""
    for grip, types in (("known", known), ("unknown", unknown)):
        if types:
            text += f"""
ACTION pickup-{grip}-part-from-conveyor
  PRECONDS: ((part-on-conveyor T) (part-in-gripper nil)
             (type-of-conveyor-part {_one_of(types)}))
  POSTCONDS: ((part-on-conveyor nil) (part-in-gripper {grip}) (robot-position over-conveyor))
  WORST-CASE-EXEC-TIME: 1.0 [seconds]
"""
    text += """
ACTION pack-part-in-box
  PRECONDS: ((part-in-gripper known))
  POSTCONDS: ((part-in-gripper nil) (robot-position over-box))
  WORST-CASE-EXEC-TIME: 1.5 [seconds]

ACTION put-part-on-table
  PRECONDS: ((part-in-gripper unknown))
  POSTCONDS: ((part-in-gripper nil) (robot-position over-table))
  WORST-CASE-EXEC-TIME: 1.0 [seconds]
"""
    return text


def _yaml_list(values: Sequence[str]) -> str:
    return "[" + ", ".join(values) + "]"


def puma(k: int, known: int | None = None, *, stem: str | None = None) -> tuple[str, str]:
    """The Puma model with ``k`` part shapes, the first ``known`` of which
    (default ``k // 2``) can be packed, and the controller of
    ``models/puma.yaml`` (which verifies for every ``k``: the rules and
    response bounds do not depend on the shapes).

    >>> domain, plan = puma(6)
    >>> "type-of-conveyor-part: square rectangle triangle hexagon circle pentagon" in domain
    True
    """
    known_shapes, unknown_shapes = _puma_parts(k, known)
    stem = stem or f"puma-{k}"
    rules = [
        "  - when: {emergency: T, part-in-gripper: nil}\n    do: push-emergency-button",
        "  - when: {part-in-gripper: known}\n    do: pack-part-in-box",
        "  - when: {part-in-gripper: unknown}\n    do: put-part-on-table",
    ]
    if known_shapes:
        rules.append("  - when: {emergency: nil, part-in-gripper: nil, part-on-conveyor: T, "
                     f"type-of-conveyor-part: {_yaml_list(known_shapes)}}}\n"
                     "    do: pickup-known-part-from-conveyor")
    if unknown_shapes:
        rules.append("  - when: {emergency: nil, part-in-gripper: nil, part-on-conveyor: T, "
                     f"type-of-conveyor-part: {_yaml_list(unknown_shapes)}}}\n"
                     "    do: pickup-unknown-part-from-conveyor")
    # The pick-ups run once per loop, the rest twice (models/puma.yaml).
    loop = [0, 1, 2, 3, 0, 1, 2, 4] if len(rules) == 5 else [0, 1, 2, 3]
    plan = "\n".join([
        f"# The Puma controller of models/puma.yaml for {k} part shapes.",
        f"domain: {stem}.circa",
        "controller:",
        *rules,
        "schedule:",
        "  test-time: 10ms",
        f"  loop: {_yaml_list([str(i) for i in loop])}",
        "",
    ])
    return _puma_domain(k, known_shapes, unknown_shapes), plan


def puma_domain_only(k: int, known: int | None = None, *, stem: str | None = None) -> tuple[str, str]:
    """The Puma domain with ``k`` shapes and a plan with no controller."""
    known_shapes, unknown_shapes = _puma_parts(k, known)
    stem = stem or f"puma-{k}"
    plan = "\n".join([
        f"# The Puma domain with {k} part shapes, no controller: circa-verify synthesizes one.",
        f"domain: {stem}.circa",
        "schedule:",
        "  test-time: 10ms",
        "",
    ])
    return _puma_domain(k, known_shapes, unknown_shapes), plan


# ---------------------------------------------------------------- files
def write_family(folder: str | Path, stem: str, domain_text: str, plan_text: str) -> tuple[Path, Path]:
    """Write ``{stem}.circa`` and ``{stem}.yaml`` into ``folder`` (created
    if needed) and return their paths. The plan must name ``{stem}.circa``."""
    named = [line.split(":", 1)[1].strip() for line in plan_text.splitlines() if line.startswith("domain:")]
    if named != [f"{stem}.circa"]:
        raise ValueError(f"the plan names {', '.join(named) or 'no domain'} as its domain, not {stem}.circa; "
                         f"generate it with stem={stem!r}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    domain_path = folder / f"{stem}.circa"
    plan_path = folder / f"{stem}.yaml"
    domain_path.write_text(domain_text)
    plan_path.write_text(plan_text)
    return domain_path, plan_path


#: The generators by family name, for benchmarks and the command line.
FAMILIES = {
    "alarms": alarms,
    "alarms-domain-only": alarms_domain_only,
    "puma": puma,
    "puma-domain-only": puma_domain_only,
}


def _member(family: str, size: int, args: tuple, options: dict) -> tuple[str, str, str]:
    """The stem ``{family}-{size}`` and the texts of member ``size`` of ``family``."""
    try:
        generator = FAMILIES[family]
    except KeyError:
        raise ValueError(f"unknown family {family!r}; the families are {', '.join(sorted(FAMILIES))}") from None
    stem = f"{family.removesuffix('-domain-only')}-{size}"
    domain_text, plan_text = generator(size, *args, stem=stem, **options)
    return stem, domain_text, plan_text


def load_member(family: str, size: int, *args, **options) -> Plan:
    """Generate member ``size`` of ``family`` and load it, through the real
    parser and plan loader, as if read from ``{family}-{size}.circa`` /
    ``.yaml`` (no file is written).

    >>> plan = load_member("alarms", 3, 25)
    >>> plan.path, len(plan.rules)
    ('alarms-3.yaml', 3)
    """
    stem, domain_text, plan_text = _member(family, size, args, options)
    return plan_from_text(plan_text, f"{stem}.yaml", domain=parse_domain(domain_text, f"{stem}.circa"))


def write_member(folder: str | Path, family: str, size: int, *args, **options) -> tuple[Path, Path]:
    """Generate member ``size`` of ``family`` and write it into ``folder``
    as ``{family}-{size}.circa`` / ``.yaml``.

    >>> import tempfile
    >>> domain, plan = write_member(tempfile.mkdtemp(), "alarms", 3, 25)
    >>> domain.name, plan.name
    ('alarms-3.circa', 'alarms-3.yaml')
    """
    stem, domain_text, plan_text = _member(family, size, args, options)
    return write_family(folder, stem, domain_text, plan_text)
