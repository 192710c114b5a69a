"""The classic CIRCA planner over concrete states: the baseline of DAP.

Seed, "DAP Technique": "the original CIRCA planner assigned these actions
working forward from a set of start states ... maintain a frontier of
reachable states and ... assign a suitable action to each reachable state"
(Musliner, Durfee & Shin 1995). This is that planner: one plan-graph node
per reachable world state, expanded forward from the initial states; each
gets an action necessarily enabled there (or no-op) that preempts every
transition to failure under SEMANTICS.md section 4; a violation undoes the
choice and the search backtracks (conflict-directed, to the latest choice
the violation rests on). It shares the plan graph, the heuristics, the
scheduler loop and the result type with :mod:`circa_verify.synthesis.dap`, so the two
differ only in the nodes: concrete states here, abstract cubes there
(``circa-verify synth --no-abstraction``).

Unlike DAP's refinements, this search is complete over memoryless
controllers with one TAP per action: when it fails within its budget in the
first round (each action at its best response bound, ``2 r``), no plan
exists for any TAP loop, and the reason names the state.
"""

from __future__ import annotations

from fractions import Fraction

from .dap import DEFAULT_BUDGET, SynthesisResult, plan_search
from ..model import Domain

__all__ = ["synthesize_classic"]


def synthesize_classic(domain: Domain, *, backend: str = "auto", budget: int = DEFAULT_BUDGET,
                       test_time: Fraction = Fraction(0), seconds: float | None = None,
                       verify: bool = True) -> SynthesisResult:
    """Plan over concrete states (the ``--no-abstraction`` baseline).

    >>> from circa_verify.language.grammar import parse_domain
    >>> d = parse_domain('''
    ... EVENT alert PRECONDS: ((emergency nil)) POSTCONDS: ((emergency T))
    ... TEMPORAL fail PRECONDS: ((emergency T)) POSTCONDS: ((failure T)) MIN-DELAY: 30
    ... ACTION push PRECONDS: ((emergency T)) POSTCONDS: ((emergency nil)) WORST-CASE-EXEC-TIME: 2
    ... INITIAL ((emergency nil))''', 'e.circa')
    >>> r = synthesize_classic(d, verify=False)
    >>> r.stats.planner, [rule.action for rule in r.plan.rules], r.stats.plan_nodes
    ('classic', ['push'], 2)
    """
    return plan_search(domain, concrete=True, backend=backend, budget=budget, test_time=test_time,
                       seconds=seconds, verify=verify, planner="classic")
