"""What the simulator returns: a :class:`SimulationReport` of runs (or of a
replay), with the worst response per TAP and the failing runs as traces.

Engines never print (STYLE.md, habit 1): :mod:`circa_verify.reports.simulation`
renders these. SEMANTICS.md sections 1 and 2 are the world they describe;
:mod:`circa_verify.simulator.engine` and :mod:`circa_verify.simulator.replay`
fill them in.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

from ..language.model import Plan
from ..results import Trace

__all__ = ["TRANSITION_KINDS", "Distributions", "RuleResponse", "ReplayCheck", "SimulationReport"]

#: What a simulated happening can be, in the order the counts are reported.
TRANSITION_KINDS = ("event", "temporal", "reliable-temporal", "action", "ghost")


@dataclass(frozen=True)
class Distributions:
    """How the randomized world and RTS draw their delays (all settable).

    ``event_mean``: mean of an event's exponential delay after it becomes
    enabled. ``temporal_mean``: mean extra delay of a temporal after its
    MIN-DELAY; ``temporal_shape`` ``"exponential"`` or ``"uniform"`` (on
    ``[0, 2 * temporal_mean]``). Reliable temporals are uniform in their
    bounds, action execution times uniform in ``(0, WCET]``.
    ``bound_probability``: chance that a draw is exactly at a bound
    (a temporal's MIN-DELAY, either bound of a reliable temporal, an action's
    WCET, the previous slot's full length at the start).
    """

    event_mean: Fraction
    temporal_mean: Fraction
    temporal_shape: str = "exponential"
    bound_probability: float = 0.05


@dataclass(frozen=True)
class RuleResponse:
    """The worst observed response of one TAP against its bound ``R``.

    A response is the time from the start of an episode of the rule
    (SEMANTICS.md section 2) to its action taking effect, the world having
    stayed in the rule's states all along. ``worst`` is None when no response
    was observed. ``exceeded``: a response longer than ``R`` was seen (only
    possible when the plan states an ``R`` below what its loop delivers).
    """

    rule: int
    action: str
    bound: Fraction
    worst: Fraction | None
    count: int

    @property
    def exceeded(self) -> bool:
        return self.worst is not None and self.worst > self.bound


@dataclass(frozen=True)
class ReplayCheck:
    """One step of a replay: what the simulated world checked, and whether
    the step was possible there."""

    step: int
    transition: str
    time: Fraction
    ok: bool
    message: str


@dataclass(frozen=True)
class SimulationReport:
    """What a simulation (or a replay) saw.

    ``traces`` holds the first failing runs (at most ``keep_traces`` of
    them) as :class:`~circa_verify.results.Trace` objects with
    ``engine="simulate"``, ``failing_runs`` the index of every failing run.
    """

    plan_path: str
    runs: int
    seed: int | None
    horizon: Fraction
    tick: Fraction
    simulated_time: Fraction
    transitions: tuple[tuple[str, int], ...]
    tests: int
    responses: tuple[RuleResponse, ...]
    failures: int
    failing_runs: tuple[int, ...]
    traces: tuple[Trace, ...]
    distributions: Distributions | None
    reasons: tuple[tuple[str, int], ...] = ()
    replay: tuple[ReplayCheck, ...] | None = None
    replay_source: str | None = None
    plan: Plan | None = field(default=None, compare=False, repr=False)

    @property
    def failed(self) -> bool:
        return self.failures > 0

    def transition_count(self, kind: str) -> int:
        return dict(self.transitions).get(kind, 0)

