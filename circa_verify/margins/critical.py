"""The critical value of one timing parameter: where the verdict changes
(issue 14, item 1), found exactly, never by sampling and rounding.

**Monotonicity.** Moving a parameter the way that hurts (a ``MIN-DELAY``
down; a ``MAX-DELAY``, an execution time, the test time or a stated response
bound up) only adds behaviour. In the exact semantics (SEMANTICS.md s. 3) a
smaller ``dmin`` weakens a guard ``x_t >= dmin``, a larger ``dmax`` or
``R_i`` (``R_i`` grows with every runtime ``r_i = test_time + wcet_i``,
section 2) weakens an invariant: every run stays a run. In the latency
bounds (s. 4) a larger ``D_max`` or a smaller ``dmin`` makes every
``L_min`` smaller and every preemption ``D_max(S) < L_min(t, S)`` harder:
the least plan graph only gains arcs. So the values that keep the plan's
verdict form an interval of the legal range, and the critical value is its
end: the nearest value, moving the hurting way from a verified plan (the
other way from a failing one: a repair hint), at which the verdict changes.

**Where the changes can be.** Held the others, each inequality of the
latency bounds is ``a * p + b`` compared with 0, ``b`` a sum of the model's
times (a multiple of ``1/Q``, :func:`~.parameters.time_grid`) and ``a`` an
integer: how often ``p`` enters the dwells ``D_max`` of the node and of its
chain of enabling predecessors. An ``L_min`` that is not 0 comes from a
simple chain (a cycle of enabling predecessors of positive dwell makes it
0), so ``|a| <= A = c * (N + 1)``, ``c`` the times ``p`` enters one dwell
(:func:`~.parameters.coefficient_bound`) and ``N`` the nodes of the finest
plan graph (:func:`~.parameters.node_bound`); a ``MIN-DELAY`` enters once
(``A = 1``). So ``Q * p`` at a change is a fraction of denominator at most
``A``, and two such fractions lie at least ``1 / A**2`` apart. For the zone
engine the same ``A`` is taken as the bound (its zones compare sums of the
model's constants along runs); the output says which bound was used.

**Methods.** ``structure`` (latency engine): two violating values whose
counterexamples end in a missed preemption give the gap
``L_min - D_max`` as an affine function of ``p``; its zero ``p*`` is
confirmed by verifying at ``p*`` (a tie is a violation) and at
``p* -+ 1 / (2 d A Q)`` on the other side (``d`` the denominator of
``Q p*``), closer than any other possible change. ``search`` (the rest):
bisection over the grid ``1/Q`` to one cell, then over exact rationals to an
interval shorter than ``1 / (A**2 Q)``, whose one fraction of denominator
at most ``A`` (the simplest, Stern-Brocot) is the change; it is verified at,
and the interval's ends on both sides were verified.

**Limits.** The search stays in the legal range (:func:`~.parameters.parameter_range`).
Upwards without a limit it stops at a cap past which the verdict cannot
change: for the latency bounds, above ``M`` (the largest ``dmin``, finite
``dmax`` and ``R_i`` of the model at its current values) every dwell ``p``
enters exceeds every ``dmin``, so every inequality ``p`` enters is decided
(false, or its ``L_min`` is 0) and the graph no longer depends on ``p``;
a ``MIN-DELAY`` above ``(N + 1) * M`` exceeds every chain. The zone
engine is checked up to ``(N + 1) * M`` (stated in the output, not proved).
An open limit (an execution time above 0) is probed within ``1 / (2 A Q)``
of it, closer than any change can be.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Callable

from ..language.model import Plan
from ..language.times import format_time
from ..results import Margin, Verdict
from .parameters import (HURTING, Parameter, coefficient_bound, largest_constant, node_bound, parameter_range,
                         time_grid, with_value)

__all__ = ["critical_value", "simplest_between", "Probe"]

#: How many times the structure method may propose a tie before the search takes over.
_STRUCTURE_TRIES = 4


def simplest_between(low: Fraction, high: Fraction) -> Fraction:
    """The fraction of smallest denominator in ``[low, high]`` (``0 <= low
    <= high``), the smallest such numerator among ties: a descent of the
    Stern-Brocot tree by continued fractions.

    >>> simplest_between(Fraction(3, 10), Fraction(2, 5)), simplest_between(Fraction(5), Fraction(7))
    (Fraction(1, 3), Fraction(5, 1))
    """
    if low > high or low < 0:
        raise ValueError(f"not an interval of non-negative numbers: [{low}, {high}]")
    floor = low.numerator // low.denominator
    if Fraction(floor) == low or floor + 1 <= high:
        return Fraction(floor) if Fraction(floor) == low else Fraction(floor + 1)
    # low and high share the whole part: recurse on the reciprocals of the fractional parts
    inner = simplest_between(1 / (high - floor), 1 / (low - floor))
    return floor + 1 / inner


@dataclass
class Probe:
    """The verdicts of one parameter at exact values (each verified once):
    ``verify(plan)`` is the engine run, ``changed(value)`` whether the
    verdict there differs from the plan's."""

    plan: Plan
    parameter: Parameter
    verify: Callable[[Plan], Verdict]
    verified: bool
    count: int = 0

    def __post_init__(self) -> None:
        self.seen: dict[Fraction, Verdict] = {}

    def verdict(self, value: Fraction) -> Verdict:
        value = Fraction(value)
        if value not in self.seen:
            self.count += 1
            self.seen[value] = self.verify(with_value(self.plan, self.parameter, value))
        return self.seen[value]

    def changed(self, value: Fraction) -> bool:
        return self.verdict(value).verified != self.verified


def _decimal_below(step: Fraction) -> Fraction:
    """The largest power of ten (in seconds) not above ``step``: a probe
    that near a value reads well and is as safe (nearer still).

    >>> _decimal_below(Fraction(1, 922))
    Fraction(1, 1000)
    """
    power = Fraction(1)
    while power > step:
        power /= 10
    return power


def _gap(verdict: Verdict) -> Fraction | None:
    """``L_min - D_max`` of a latency counterexample's missed preemption
    (None when it has none, or its ``L_min`` is 0)."""
    trace = verdict.trace
    if trace is None or trace.reason.kind != "missed-preemption":
        return None
    reason = trace.reason
    if reason.left is None or reason.right is None or reason.right == 0:
        return None   # an L_min floored at 0 is no affine piece to read
    return reason.right - reason.left


def critical_value(plan: Plan, parameter: Parameter, engine: str, verify: Callable[[Plan], Verdict],
                   current: Verdict) -> Margin:
    """The critical value of ``parameter`` (module docstring), for a plan
    whose verdict is ``current``; ``verify(plan)`` runs the engine."""
    return _Search(plan, parameter, engine, verify, current).run()


class _Search:
    def __init__(self, plan: Plan, parameter: Parameter, engine: str, verify: Callable[[Plan], Verdict],
                 current: Verdict) -> None:
        self.plan, self.parameter, self.engine = plan, parameter, engine
        self.probe = Probe(plan, parameter, verify, current.verified)
        self.probe.seen[parameter.value] = current
        self.direction = HURTING[parameter.kind] * (1 if current.verified else -1)
        self.grid = time_grid(plan)
        nodes = node_bound(plan.domain, len(plan.rules or ()))
        latency = engine == "latency"
        self.bound = 1 if (latency and parameter.kind == "min-delay") else coefficient_bound(plan, parameter) * (nodes + 1)
        self.nodes = nodes
        self.tries = 0
        self.proposed: set[Fraction] = set()

    # -- coordinates: x = direction * value grows towards the change
    def x(self, value: Fraction) -> Fraction:
        return self.direction * value

    def value(self, x: Fraction) -> Fraction:
        return self.direction * x

    def margin(self, critical: Fraction | None, verdict: bool | None, method: str, note: str) -> Margin:
        text = None if verdict is None else ("verified" if verdict else "violation")
        return Margin(self.parameter.kind, self.parameter.name, self.parameter.value, critical, text, method,
                      note=note, verifications=self.probe.count)

    def _far_end(self) -> tuple[Fraction | None, bool, str]:
        """The far end of the legal range the way the search goes: (value,
        open, what it is); None: no room at all."""
        p0 = self.parameter.value
        limits = parameter_range(self.plan, self.parameter)
        if self.direction < 0:
            return limits.low, limits.low_open, "its lower limit"
        if limits.high is not None:
            return limits.high, limits.high_open, "its upper limit"
        big = max(largest_constant(self.plan, self.parameter), p0)
        if self.engine == "latency" and self.parameter.kind != "min-delay":
            return big + 1, False, ("the cap past which it exceeds every other bound of the model, where the "
                                    "latency bounds no longer depend on it")
        cap = (self.nodes + 1) * big + 1
        if self.engine == "latency":
            return cap, False, "the cap past which it exceeds every chain of dwells (the verdict cannot change beyond)"
        return cap, False, "the cap (N + 1) * M (the verdict was not examined beyond)"

    def run(self) -> Margin:
        p0 = self.parameter.value
        end, end_open, what = self._far_end()
        stay = "verified" if self.probe.verified else "a violation"
        if end == p0 and not end_open:
            return self.margin(None, None, "search", f"at {what} ({format_time(end)}): it cannot move that way")
        if end_open:
            step = _decimal_below(Fraction(1, 2 * self.bound * self.grid))
            near = end - self.direction * step
            if self.x(near) <= self.x(p0):
                near = (end + p0) / 2
            if not self.probe.changed(near):
                return self.margin(None, None, "search",
                                   f"stays {stay} for every value down to {format_time(end)} (exclusive; checked at "
                                   f"{format_time(near)}, nearer than any change can be)")
            high = near
        else:
            if not self.probe.changed(end):
                return self.margin(None, None, "search", f"stays {stay} up to {what}, {format_time(end)}"
                                   if self.direction > 0 else f"stays {stay} down to {what}, {format_time(end)}")
            high = end
        self.low, self.high = p0, high
        found = self._structure(self.low, self.high)
        if found is not None:
            return found
        # bisection over the grid 1/Q
        q = self.grid
        while True:
            lx, hx = self.x(self.low) * q, self.x(self.high) * q
            middle = (lx + hx) / 2
            candidate = Fraction(middle.numerator // middle.denominator)
            if not lx < candidate < hx:
                candidate += 1
            if not lx < candidate < hx:
                break
            self._split(self.value(candidate / q))
            found = self._structure(self.low, self.high)
            if found is not None:
                return found
        found = self._structure(self.low, self.high, extra=True)
        if found is not None:
            return found
        # within one cell: the simplest fraction of the bracket, confirmed, else halve the bracket
        width = Fraction(1, self.bound ** 2)
        guessed: set[Fraction] = set()
        while (self.x(self.high) - self.x(self.low)) * q >= width:
            a, b = sorted((self.low * q, self.high * q))
            guess = simplest_between(a, b) / q
            if guess not in guessed and (guess * q).denominator <= self.bound:
                guessed.add(guess)
                found = self._confirm(guess)
                if found is not None:
                    return found
                continue
            self._split((self.low + self.high) / 2)
            found = self._structure(self.low, self.high)
            if found is not None:
                return found
        a, b = sorted((self.low * q, self.high * q))
        simplest = simplest_between(a, b) / q
        note = (f"search: the change is the one fraction of denominator at most {self.bound} (in units of "
                f"1/{q} s) in [{format_time(a / q)}, {format_time(b / q)}]; verified at it and on both sides")
        if (simplest * q).denominator > self.bound:
            note += " (warning: its denominator exceeds the bound)"
        return self.margin(simplest, self.probe.verdict(simplest).verified, "search", note)

    def _split(self, point: Fraction) -> None:
        """Verify at ``point`` inside the bracket and keep the half holding the change."""
        if self.probe.changed(point):
            self.high = point
        else:
            self.low = point

    def _confirm(self, guess: Fraction) -> Margin | None:
        """``guess`` is the change when the verdict is the plan's just before
        it and the other just after it, within ``1 / (2 d A Q)`` (nearer
        than any other possible change); else the bracket shrinks."""
        d = (guess * self.grid).denominator
        step = _decimal_below(Fraction(1, 2 * d * self.bound * self.grid))
        before, after = guess - self.direction * step, guess + self.direction * step
        if self.x(before) > self.x(self.low):
            if self.probe.changed(before):
                self.high = before
                return None
            self.low = before
        if self.x(after) < self.x(self.high):
            if not self.probe.changed(after):
                self.low = after
                return None
            self.high = after
        verdict = self.probe.verdict(guess).verified
        return self.margin(guess, verdict, "search",
                           f"search: the verdict changes at {format_time(guess)}: checked at it and {format_time(step)} "
                           f"either side, nearer than any other change can be (denominator bound {self.bound} "
                           f"in units of 1/{self.grid} s)")

    def _structure(self, low: Fraction, high: Fraction, extra: bool = False) -> Margin | None:
        """The latency bounds' tie between two violating values of one piece
        (the same preemption missed), confirmed; None when it does not answer."""
        if self.engine != "latency" or self.tries >= _STRUCTURE_TRIES:
            return None
        # the violating side: beyond the change for a verified plan, the plan's side for a failing one
        away = 1 if self.probe.verified else -1
        violating = [(v, verdict) for v, verdict in self.probe.seen.items()
                     if not verdict.verified and _gap(verdict) is not None]
        if not violating:
            return None
        violating.sort(key=lambda item: away * self.x(item[0]))
        v1, first = violating[0]
        if self.x(v1) != self.x(high if away > 0 else low):
            return None   # the nearest violating value has no missed preemption to read
        piece = _piece(first)
        # the next violating values beyond v1, if they miss the same preemption: three on one line
        # are one affine piece (two suffice once the bracket is one grid cell)
        same = [item for item in violating[1:3] if _piece(item[1]) == piece]
        if len(same) == 2 and len(violating) > 2 and _piece(violating[1][1]) == piece:
            (v2, second), (v3, third) = same
            g1, g2, g3 = _gap(first), _gap(second), _gap(third)
            if (g2 - g1) * (v3 - v1) != (g3 - g1) * (v2 - v1):
                return None   # not one line: a kink between them
        elif extra and len(violating) > 1 and _piece(violating[1][1]) == piece:
            v2, second = violating[1]
        elif not extra:
            return None
        else:
            # one more violating value near v1 (a quarter of the bracket beyond it)
            v2 = self._beyond(v1, away * (self.x(high) - self.x(low)) / 4)
            if v2 is None or v2 in self.probe.seen:
                return None
            self.tries += 1
            second = self.probe.verdict(v2)
            if second.verified or _piece(second) != piece:
                return None
        g1, g2 = _gap(first), _gap(second)
        if g1 == g2:
            return None
        tie = v1 - g1 * (v1 - v2) / (g1 - g2)
        if not self.x(low) <= self.x(tie) <= self.x(high) or tie in self.proposed:
            return None
        self.proposed.add(tie)
        self.tries += 1
        d = (tie * self.grid).denominator
        if d > self.bound:
            return None
        step = _decimal_below(Fraction(1, 2 * d * self.bound * self.grid))
        # a tie violates; the other side (towards the plan's verdict when it verifies, beyond when it fails)
        other = tie - self.direction * step if self.probe.verified else tie + self.direction * step
        if not parameter_range(self.plan, self.parameter).contains(other):
            return None
        if self.probe.verdict(tie).verified or not self.probe.verdict(other).verified:
            return None
        return self.margin(tie, False, "structure",
                           f"structure: L_min - D_max of the missed preemption of {piece[0]} is affine in it, "
                           f"0 at {format_time(tie)} (a tie is a violation); verified at {format_time(other)}, "
                           f"nearer than any other change can be")


    def _beyond(self, value: Fraction, shift: Fraction) -> Fraction | None:
        """``value`` moved by ``shift`` in x, pulled back into the legal range
        (half way to its end) when it would leave it; None: no room."""
        moved = self.value(self.x(value) + shift)
        limits = parameter_range(self.plan, self.parameter)
        if limits.contains(moved):
            return moved
        end = limits.low if moved < value else limits.high
        if end is None or end == value:
            return None
        half = (value + end) / 2
        return half if limits.contains(half) and half != value else None


def _piece(verdict: Verdict) -> tuple[str | None, str]:
    """Which preemption a latency counterexample misses: its transition and
    the dwell's source (the same affine piece while these stay)."""
    reason = verdict.trace.reason if verdict.trace is not None else None
    return (None, "") if reason is None else (reason.transition, reason.left_label)
