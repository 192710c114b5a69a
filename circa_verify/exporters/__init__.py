"""Exports of the closed loop of SEMANTICS.md section 3 to other model
checkers: :func:`.tchecker.export_tchecker` and :func:`.uppaal.export_uppaal`,
both in two encodings: ``symbolic`` (the default, :mod:`.symbolic`: integer
variables and one edge per transition and outcome) and ``states`` (one
location per reachable location of
:func:`circa_verify.semantics.closedloop.build_closed_loop`, laid out by
:mod:`.common`)."""
