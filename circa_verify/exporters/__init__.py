"""Exports of the closed loop of SEMANTICS.md section 3 to other model
checkers: :func:`.tchecker.export_tchecker` and :func:`.uppaal.export_uppaal`,
both laid out from :func:`circa_verify.semantics.closedloop.build_closed_loop` by
:mod:`.common`."""
