"""Synthesis: the planner (DAP and the classic planner), the TAP compiler and the scheduler.

The planner (seed, "Dynamic Abstraction Planning"), on the cube algebra of
:mod:`circa_verify.semantics.cubes`: ``graph`` (the incremental abstract plan graph) -> ``search``
(the refinement search) -> ``explain`` (why no plan) and ``minimize`` (the
tests) -> ``loops`` (the loops planned against) -> ``planner`` (the
planning rounds and the portfolio). The TAP compiler (seed, Fig. 3):
``taps``, with ``maxper`` (the preemption inequalities) and ``minimize``.
The scheduler: ``schedule`` (the front), ``pinwheel`` (its engines),
``relaxation`` (what would have to give). Renderers are in
:mod:`circa_verify.reports.synthesis` and :mod:`circa_verify.reports.taps`.
"""
