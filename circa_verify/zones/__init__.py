"""The zone engine: SEMANTICS.md section 3 decided exactly (issue 5).

- :mod:`.dbm`: difference-bound matrices on numpy integer arrays;
- :mod:`.engine`: :func:`~.engine.verify_zone`, the zone-graph search over
  :mod:`circa_verify.semantics.closedloop`;
- :mod:`.trace`: exact timed counterexamples from a symbolic path;
- :mod:`.evidence`: the reachable symbolic states as a certificate;
- :mod:`.replay` and :mod:`.certcheck`: the independent checkers (they read
  :mod:`.reference` and :mod:`.qdbm`, never the engine or the closed loop).
"""
