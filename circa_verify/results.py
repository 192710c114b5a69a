"""What engines return: verdicts, counterexample traces, statistics.

Engines never print (STYLE.md, habit 1): they return a :class:`Verdict`;
``render`` turns it into text, JSON, SARIF or JUnit. A violation is a result,
not an exception.

A trace is the same object for both engines (INTERFACE.md section 3):
numbered steps from an initial state, each with the transition, its kind and
delay bounds, the exact delay before it (zone engine), the features that
changed, and at the end the :class:`Reason` it is a failure.

A verified plan of a domain with GOALS also carries a :class:`GoalReport`
(issue 12, item 7): whether a goal state is reachable under the controller,
the shortest run to one (steps of the same shape as a trace's), and the goal
literals no reachable state satisfies. It is never part of the verdict.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from .language.times import exact_text

__all__ = ["TraceStep", "Reason", "Trace", "GoalReport", "Slack", "Verdict", "Margin", "MarginReport",
           "REASON_KINDS", "ROUTES", "MARGIN_KINDS", "MARGIN_METHODS", "json_ready"]

#: Why a run is a failure.
REASON_KINDS = (
    "missed-preemption",   # latency: D_max(S) is not < L_min(t, S) for t to failure
    "deadline",            # zone: a transition to failure fires after its clock allows
    "inappropriate-action",  # an action (or ghost) lands where its precondition is false
    "ambiguous",           # two rules with different actions both hold
    "failure-outcome",     # an unpreempted transition goes to failure (general)
)


#: The routes of engine ``exact`` (:mod:`circa_verify.zones.exact`), each with
#: the engine whose search made its answer (and whose certificate it writes).
ROUTES: dict[str, str] = {
    "latency-proof": "latency",   # the latency bounds verify: verified exactly (SEMANTICS.md s. 5)
    "zone-restricted": "zone",    # a zone search cut down to the latency counterexample's states
    "zone": "zone",               # the whole zone search
}


@dataclass(frozen=True)
class TraceStep:
    """One step of a counterexample.

    ``transition`` is the transition's name; ``kind`` its kind, or ``ghost``
    for a pending ghost landing. ``state`` is the world after the step as
    ``(feature, value)`` pairs (``None``: FAILURE); ``changed`` lists
    ``(feature, old, new)``. ``delay`` is the exact time elapsed since the
    previous step (zone engine), ``None`` where the engine has no clocks.
    """

    transition: str
    kind: str
    dmin: Fraction | None
    dmax: Fraction | None
    state: tuple[tuple[str, str], ...] | None
    changed: tuple[tuple[str, str, str], ...] = ()
    delay: Fraction | None = None
    ghost: str | None = None
    rule: int | None = None
    node: str | None = None
    note: str = ""
    dwell: Fraction | None = None
    dwell_source: str = ""


@dataclass(frozen=True)
class Reason:
    """Why the last state of a trace is a violation.

    ``message`` is the full sentence shown to the user, for example
    ``R(push-emergency-button) = 30 s is not < L_min(emergency-failure) = 30 s``.
    ``left``/``right`` are both sides of a violated inequality, when there is
    one; ``transition`` the transition at fault; ``rules`` the rules at fault.
    """

    kind: str
    message: str
    transition: str | None = None
    rules: tuple[int, ...] = ()
    left: Fraction | None = None
    right: Fraction | None = None
    left_label: str = ""
    right_label: str = ""
    precondition: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in REASON_KINDS:
            raise ValueError(f"unknown reason kind {self.kind!r}")


@dataclass(frozen=True)
class Trace:
    """A counterexample: the initial state, the steps, and the reason."""

    engine: str
    initial: tuple[tuple[str, str], ...]
    steps: tuple[TraceStep, ...]
    reason: Reason
    initial_rule: int | None = None


@dataclass(frozen=True)
class GoalReport:
    """Goal reachability under a verified controller (SEMANTICS.md: the
    goal region of :func:`circa_verify.semantics.definitions.goal_status`).

    ``goals`` are the literals of the domain's GOALS as written;
    ``reachable``: some reachable state satisfies all of them; ``unmet``:
    those no reachable state satisfies. ``initial``/``steps``/
    ``initial_rule`` are the shortest run (fewest steps) from an initial
    state into the goal region, as in a :class:`Trace` (zone engine: exact
    delays that realize it; latency engine: a path of the finest plan graph,
    which may contain runs the exact semantics rules out); empty when the
    goal is unreachable or holds initially (``steps`` empty, ``initial``
    set). ``engine`` says which reached set answered.
    """

    engine: str
    goals: tuple[str, ...]
    reachable: bool
    unmet: tuple[str, ...] = ()
    initial: tuple[tuple[str, str], ...] | None = None
    steps: tuple[TraceStep, ...] = ()
    initial_rule: int | None = None


@dataclass(frozen=True)
class Slack:
    """The tightest preemption of a verified plan (issue 14, item 2).

    Latency engine: the smallest ``L_min(t, S) - D_max(S)`` over the reached
    nodes ``S`` of the plan graph where a nonvolitional ``t`` to failure is
    enabled and preempted (SEMANTICS.md section 4), with that ``t`` and
    ``S`` (``node``: the node described as ``feature=value, ...``).
    Zone engine: the smallest ``dmin(t) - sup x_t`` over the reachable
    symbolic states where such a ``t`` is enabled (how near its clock comes
    to letting it fire; section 3). ``value`` is exact seconds; ``engine``
    says which reading it is.
    """

    engine: str
    value: Fraction
    transition: str
    node: str
    lmin: Fraction | None = None
    dmax: Fraction | None = None


@dataclass
class Verdict:
    """An engine's answer for one plan.

    ``evidence`` is engine-specific material the certificate writer turns
    into a certificate (present when ``verified``); ``stats`` holds figures
    for the report (nodes, arcs, refinements, zones, seconds, ...).

    :func:`circa_verify.verify` also fills in ``plan`` (the plan verified:
    the synthesized one when the plan file had no controller),
    ``synthesis`` (the planner's result in that case, else None) and
    ``certificate`` (the certificate of a verified plan as JSON-ready data,
    the dict ``circa-verify --cert`` writes). None of them is part of the
    verdict's JSON output.

    ``goals`` is the :class:`GoalReport` of a verified plan whose domain has
    GOALS (None otherwise); it never changes ``verified``.

    ``route`` (engine ``exact`` only, else None) is the route that answered,
    a key of :data:`ROUTES`; :attr:`proof_engine` the engine whose search
    made the answer.
    """

    engine: str
    verified: bool
    trace: Trace | None = None
    stats: dict[str, Any] = field(default_factory=dict)
    evidence: Any = None
    goals: GoalReport | None = None
    plan: Any = field(default=None, repr=False, compare=False)
    synthesis: Any = field(default=None, repr=False, compare=False)
    certificate: dict[str, Any] | None = field(default=None, repr=False, compare=False)
    route: str | None = None
    slack: Slack | None = None

    def below_margin(self, min_margin: Fraction | None) -> bool:
        """A verified plan whose tightest preemption slack is below
        ``min_margin`` (``circa-verify --min-margin``; issue 14, item 2).
        A plan without a slack (no preemption to measure) is never below."""
        return (min_margin is not None and self.verified and self.slack is not None
                and self.slack.value < min_margin)

    @property
    def proof_engine(self) -> str:
        """The engine whose search made this answer: ``engine``, or for
        engine ``exact`` the engine of its route."""
        if self.route is None:
            return self.engine
        return ROUTES[self.route]


#: The timing parameters ``circa-verify margin`` moves (issue 14, item 1).
MARGIN_KINDS = ("min-delay", "max-delay", "wcet", "test-time", "response")

#: How a critical value was found: from the latency bounds' linear
#: inequalities, or by a search over exact rationals that re-verifies.
MARGIN_METHODS = ("structure", "search")


@dataclass(frozen=True)
class Margin:
    """One parameter's critical value (issue 14, item 1).

    ``kind`` is one of :data:`MARGIN_KINDS`; ``name`` the transition or
    action (None for ``test-time``); ``value`` the parameter's value in the
    plan; ``critical`` the nearest value, moving the parameter the way that
    hurts a verified plan (a delay down, a time or bound up) or helps a
    failing one, at which the verdict changes (None: it never does);
    ``critical_verdict`` the verdict *at* ``critical`` (``verified`` or
    ``violation``); ``method`` one of :data:`MARGIN_METHODS`; ``note``
    what was checked; ``verifications`` how many verifications it took.
    """

    kind: str
    name: str | None
    value: Fraction
    critical: Fraction | None
    critical_verdict: str | None
    method: str
    note: str = ""
    verifications: int = 0

    @property
    def margin(self) -> Fraction | None:
        """How far the critical value lies from the plan's value (None: no change)."""
        return None if self.critical is None else abs(self.critical - self.value)


@dataclass
class MarginReport:
    """``circa-verify margin`` for one plan: its verdict and the margins;
    ``stats``: verifications, seconds, and whether the controller was
    synthesized first."""

    plan: str
    engine: str
    verdict: str
    margins: list[Margin] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)


def json_ready(value: Any) -> Any:
    """``value`` with exact times as strings (``"29999/1000"``), tuples as
    lists and keys as strings: what JSON output and certificates hold."""
    if isinstance(value, Fraction):
        return exact_text(value)
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value
