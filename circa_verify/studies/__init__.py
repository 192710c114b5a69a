"""Studies: design-space sweeps and simulation campaigns over many plans
or runs, on a local pool of worker processes or a Dask cluster (issue 16).

:mod:`.grid` reads ``--vary`` into axes and orders the grid; :mod:`.runner`
sends points, as text, to ``dask.distributed`` workers and verifies each
there in full; :mod:`.store` keeps them in sqlite so a study resumes;
:mod:`.sweep` puts these together (:func:`run_sweep`); :mod:`.pictures`
draws a study with matplotlib. The engines are run through the caller's
``verify`` (:func:`circa_verify.api.sweep`), so this package never picks an
engine itself and never prints.
"""

from __future__ import annotations

from .grid import Axis, parse_axes, parse_vary
from .sweep import VERDICTS, SweepPoint, SweepReport, run_sweep, stored_reports

__all__ = ["Axis", "parse_axes", "parse_vary", "SweepPoint", "SweepReport", "run_sweep", "stored_reports", "VERDICTS"]
