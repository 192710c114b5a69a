"""The untimed transition closure of a domain: which states its transitions
can reach from a set, ignoring time and any controller.

Not a verdict of SEMANTICS.md (time and the controller matter there); it is
an over-approximation engines may use to bound the states worth looking at,
and the workload of ``benchmarks/bench_symbolic.py``. Fixpoints are small
named loops over :class:`~.protocol.StateSpace` operations (STYLE.md: omega).
"""

from __future__ import annotations

from typing import Iterable

from ..language.model import Transition
from .protocol import StateSet, StateSpace

__all__ = ["reachable_layers", "reachable"]


def reachable_layers(space: StateSpace, initial: StateSet, transitions: Iterable[Transition]) -> list[StateSet]:
    """Breadth-first: layer ``k`` holds the states first reached in ``k``
    steps (layer 0 is ``initial``); their union is the closure.

    A counterexample to a state of layer ``k`` walks back through layers
    ``k-1 .. 0`` with :meth:`StateSpace.preimage`.
    """
    steps = tuple(transitions)
    layers = [initial]
    reached = initial
    frontier = initial
    while not space.is_empty(frontier):
        successors = space.empty
        for transition in steps:
            successors = space.union(successors, space.successors(frontier, transition))
        frontier = space.difference(successors, reached)
        reached = space.union(reached, frontier)
        if not space.is_empty(frontier):
            layers.append(frontier)
    return layers


def reachable(space: StateSpace, initial: StateSet, transitions: Iterable[Transition]) -> StateSet:
    """The closure by chaining: apply the transitions one after another to
    the growing set until a whole pass adds nothing. Same result as the
    union of :func:`reachable_layers`, usually in fewer, cheaper images (the
    set stays a product where the layers are counting constraints)."""
    steps = tuple(transitions)
    reached = initial
    while True:
        before = reached
        for transition in steps:
            reached = space.union(reached, space.successors(reached, transition))
        if space.equal(reached, before):
            return reached
