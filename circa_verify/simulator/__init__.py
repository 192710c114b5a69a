"""The discrete-event simulator of the real-time subsystem (SEMANTICS.md sections 1 and 2).

``engine`` runs the TAP loop against a randomized world, ``replay`` drives
the world along a counterexample, both returning the ``report`` types on the
``timing`` grid; ``circa_verify.reports.simulation`` renders them.
"""
