"""The definitions of SEMANTICS.md sections 1-4, each computed in one place.

``bounds``: the response bound ``R`` (section 2). ``definitions``: section
4's ``D_max``, possibly and necessarily enabled, the arcs out of a node,
enabling predecessors, ``W`` and ``L_min`` and the preemption test, written
over a region algebra that three representations provide: explicit states
and feature cubes (``regions``, on the one cube algebra ``cubes``) and BDD
node sets (:class:`circa_verify.latency.loop.SymbolicRegions`). ``world``:
explicit states, rules and successors (sections 1-2). ``plangraph``: the
finest plan graph as data. ``closedloop``: section 3's timed automaton, the
one construction the zone engine and both exporters read. ``budget``: the
resource limits every search polls (``--max-memory``, ``--timeout``;
INTERFACE.md section 3). The checkers'
deliberate re-derivations are :mod:`circa_verify.certify.checker` and
:mod:`circa_verify.zones.reference`.
"""
