"""Why no plan exists, in the domain's terms (issue 7, deliverable 4).

Seed, "Dynamic Abstraction Planning"; SEMANTICS.md section 4. A failed
search leaves dead ends (:class:`~circa_verify.synthesis.search.DeadEnd`);
:func:`no_plan_reason` picks the most specific one and reads its conflict
as a :class:`NoPlanReason`: the state set, the transition, the ``L_min`` it
needed and the best response bound any action could get. A search that ran
out of budget is reported as "none found", never as a proof.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from ..language.times import format_time
from ..semantics.cubes import NOOP, CompiledDomain
from .graph import Conflict
from .search import RefinementSearch

__all__ = ["NoPlanReason", "no_plan_reason", "LATENCY_BOUND_REASONS"]

#: reasons for "no plan" that rest on the latency bounds' pessimism, so a
#: controller the exact semantics proves safe may still exist
LATENCY_BOUND_REASONS = ("deadline", "unschedulable", "budget")


@dataclass(frozen=True)
class NoPlanReason:
    """Why no plan exists, in the domain's terms (never a bare "no plan").

    ``kind``: ``unpreemptable-event`` (an event to failure is enabled in a
    reachable state), ``deadline`` (the best response bound any enabled action
    could get is not below the bound the transition allows), ``no-action``
    (no action enabled there disables the threat), ``unschedulable`` (no TAP
    loop meets the bounds), ``budget`` (the search ran out; the most specific
    dead end is given). ``cube`` is the state set as ``(feature, values)``.
    """

    kind: str
    message: str
    cube: tuple[tuple[str, tuple[str, ...]], ...] = ()
    transition: str | None = None
    needed: Fraction | None = None
    best: Fraction | None = None
    best_action: str | None = None
    proved: bool = True

    def __str__(self) -> str:
        return self.message



def _best_bound(c: CompiledDomain, cube, t: int, response) -> tuple[Fraction | None, str | None]:
    """The least response bound of an action necessarily enabled on ``cube``
    whose every outcome disables ``t`` (None: no such action)."""
    best: tuple[Fraction, str] | None = None
    for a in c.actions:
        if not c.within(cube, c.pre[a]) or None in c.effects[a]:
            continue
        if any(c.meets(c.image(cube, a, e), c.pre[t]) for e in c.effects[a]):
            continue
        r = response[a]
        if best is None or r < best[0]:
            best = (r, c.trans[a].name)
    return (best[0], best[1]) if best else (None, None)


def no_plan_reason(search: RefinementSearch, response, proved: bool) -> NoPlanReason:
    """The located why of a failed search: the most specific dead end, and
    there the conflict of its best alternative (actions before no-op)."""
    c = search.c
    if search.start_conflict is not None:
        cf = search.start_conflict
        return _explain(c, search.g.cubes[cf.node[0]], cf, response, proved, "")
    dead = sorted(search.dead_ends, key=lambda d: (c.size(d.leaf_cube), d.order))
    for end in dead:
        tried = [(alt, cf, cube) for alt, cf, cube in end.conflicts if cf is not None]
        if not tried:
            continue
        # the conflict of the first action tried (the heuristic's best), else no-op's
        acts = [item for item in tried if item[0] is not None and item[0] != NOOP]
        alt, cf, cube = (acts or tried)[0]
        return _explain(c, end.leaf_cube, cf, response, proved, end.reached_by, cube)
    cube = dead[0].leaf_cube if dead else c.full
    threats = search.threats(cube)
    name = c.trans[threats[0]].name if threats else None
    msg = (f"in the reachable state(s) {c.text(cube)}, no assignment and no refinement passed"
           + (f" ({name} leads to failure there)" if name else ""))
    return _finish(NoPlanReason("no-action", msg, c.describe(cube), name, proved=proved), proved)


def _explain(c: CompiledDomain, where_cube, cf: Conflict, response, proved: bool, reached: str,
             at_cube=None) -> NoPlanReason:
    at_cube = at_cube if at_cube is not None else where_cube
    where = c.text(where_cube)
    name = c.trans[cf.transition].name if cf.transition is not None else None
    tail = f" ({reached})" if reached and reached != "an initial state" else (" (an initial state)" if reached else "")
    detail = f"; {cf.detail}" if cf.detail else ""
    if cf.kind == "event":
        msg = (f"in the reachable state(s) {c.text(at_cube)}{tail}, the event {name} leads to failure; "
               f"an event may happen at once (delay 0), so nothing can preempt it")
        return _finish(NoPlanReason("unpreemptable-event", msg, c.describe(at_cube), name, Fraction(0), None,
                                    None, proved), proved)
    if cf.kind == "missed-preemption":
        t = cf.transition
        needed = cf.lmin if cf.lmin is not None else c.trans[t].dmin
        best, best_action = _best_bound(c, at_cube, t, response)
        kind_text = f"{c.trans[t].kind} {name}"
        if best is None:
            msg = (f"in the reachable state(s) {c.text(at_cube)}{tail}, the {kind_text} leads to failure after "
                   f"MIN-DELAY {format_time(c.trans[t].dmin)} and no action enabled in all of them disables it "
                   f"(its precondition {c.text(c.pre[t])} stays true after each){detail}")
            return _finish(NoPlanReason("no-action", msg, c.describe(at_cube), name, needed, None, None, proved), proved)
        msg = (f"in the reachable state(s) {c.text(at_cube)}{tail}, the {kind_text} leads to failure: "
               f"it must be preempted within L_min = {format_time(needed)}")
        if needed < c.trans[t].dmin:
            msg += f" (its MIN-DELAY {format_time(c.trans[t].dmin)} less the time its clock may already have run)"
        msg += (f", but the best response bound any action that disables it could get is "
                f"R({best_action}) = {format_time(best)}")
        if not best < needed:
            msg += f", which is not < {format_time(needed)}"
        else:
            msg += (f" < {format_time(needed)}, and with it the plan fails elsewhere"
                    + (f": {cf.detail}" if cf.detail else ""))
        return _finish(NoPlanReason("deadline", msg + ("" if best < needed else detail), c.describe(at_cube), name,
                                    needed, best, best_action, proved), proved)
    if cf.kind == "inappropriate":
        msg = (f"in the reachable state(s) {where}{tail}, the action {name} can take effect late, where its "
               f"precondition {c.text(c.pre[cf.transition])} is false ({c.text(at_cube)}){detail}: "
               f"an inappropriate action")
        return _finish(NoPlanReason("inappropriate", msg, c.describe(where_cube), name, proved=proved), proved)
    msg = f"in the reachable state(s) {c.text(at_cube)}{tail}, the action {name} has an outcome to failure"
    return _finish(NoPlanReason("failure-outcome", msg, c.describe(at_cube), name, proved=proved), proved)


def _finish(reason: NoPlanReason, proved: bool) -> NoPlanReason:
    if proved:
        return reason
    return NoPlanReason("budget", "the search budget ran out before a plan was found; the most specific dead end: "
                        + reason.message, reason.cube, reason.transition, reason.needed, reason.best,
                        reason.best_action, False)

