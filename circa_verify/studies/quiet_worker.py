"""A Dask worker preload for the local pool (:func:`.runner.open_client`):
the worker processes ignore Ctrl-C, which the terminal sends to the whole
process group, so only the command stops them (closing its cluster),
quietly, instead of each dying with a traceback."""

from __future__ import annotations

import signal
import threading

__all__ = ["dask_setup"]


def dask_setup(worker: object) -> None:
    """Called by Dask in each worker process as it starts."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
