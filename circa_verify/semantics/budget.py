"""The resource budget of a search: ``--max-memory`` and ``--timeout``.

INTERFACE.md section 3: a search that stops at a resource limit (memory or
time) exits 4, says which limit, how far it got and what might answer
instead, and is never a verdict. The limits are kept cooperatively: every
search loop (the zone engine's reachability, the latency engine's
fixpoints, the planner, the exporters' and the closed loop's state
enumeration, the simulator's runs) calls :func:`checkpoint` with how far it
has got, and :func:`checkpoint` raises :class:`ResourceLimitReached` once
the process's resident memory passes ``max_memory`` or the budget's time is
up. ``RLIMIT_AS`` is not set: CUDD and numpy abort rather than raise when an
allocation fails, which would lose the message; a ``MemoryError`` that
slips past the checks is mapped to the same exit 4 at the command's edge.

The budget in force is a context variable (:func:`active`), so the engines
need no extra parameter: the API activates the limits a caller gives, the
command line those of its options. Without one, :func:`default_budget`
applies: 3/4 of the machine's memory (or of the cgroup's limit, if lower),
and no timeout.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import resource
import time
from dataclasses import dataclass
from fractions import Fraction
from typing import Iterator

from ..language.errors import CircaError
from ..language.limits import size_text
from ..language.times import format_time

__all__ = ["Budget", "ResourceLimitReached", "active", "checkpoint", "current", "default_budget",
           "default_max_memory", "resident_memory", "parse_size"]

#: Memory is measured at most this often (seconds): reading it costs a system call.
_MEMORY_EVERY = 0.02


class ResourceLimitReached(CircaError):
    """A search stopped at a resource limit (exit 4, never a verdict).

    ``limit`` is ``memory`` or ``time``; ``reached`` says what was hit
    (``1.5 GiB resident, the limit is 1 GiB``); ``progress`` how far the
    search got (``12,000 zones explored``); ``instead`` what might answer
    (filled in by the API, which knows the command)."""

    def __init__(self, limit: str, reached: str, progress: str, seconds: float, instead: str = "") -> None:
        self.limit = limit
        self.reached = reached
        self.progress = progress
        self.seconds = seconds
        self.instead = instead
        super().__init__(self.render())

    def render(self) -> str:
        option = "--max-memory" if self.limit == "memory" else "--timeout"
        text = (f"stopped at the {self.limit} limit ({option}): {self.reached}; "
                f"after {self.seconds:.1f} s, {self.progress}; no verdict")
        if self.instead:
            text += f"\n  hint: {self.instead}"
        return text

    def __str__(self) -> str:
        return self.render()


@dataclass
class Budget:
    """Limits for one command or API call: ``max_memory`` bytes of resident
    memory, ``timeout`` seconds from ``started`` (``time.monotonic()``);
    None is no limit. ``per_search``: the limits of a command, each search
    of which gets its own ``timeout`` (the API starts a fresh budget from
    it, :meth:`for_search`)."""

    max_memory: int | None = None
    timeout: float | None = None
    started: float = 0.0
    per_search: bool = False

    def __post_init__(self) -> None:
        if not self.started:
            self.started = time.monotonic()
        self._next_memory_check = 0.0

    def for_search(self) -> Budget:
        """The budget one search runs under: this one, or a fresh copy
        whose clock starts now when this one is a command's (``per_search``)."""
        return Budget(self.max_memory, self.timeout) if self.per_search else self

    def poll(self, done: int, what: str) -> None:
        """Raise :class:`ResourceLimitReached` if a limit is passed; ``done``
        ``what`` says how far the caller has got (``done=12000``,
        ``what="zones explored"``)."""
        now = time.monotonic()
        if self.timeout is not None and now - self.started > self.timeout:
            raise ResourceLimitReached("time", f"the timeout is {format_time(Fraction(str(self.timeout)))}",
                                       f"{done:,} {what}",
                                       now - self.started)
        if self.max_memory is not None and now >= self._next_memory_check:
            self._next_memory_check = now + _MEMORY_EVERY
            used = resident_memory()
            if used > self.max_memory:
                raise ResourceLimitReached("memory", f"{size_text(used)} in use, the limit is "
                                           f"{size_text(self.max_memory)}", f"{done:,} {what}", now - self.started)


def resident_memory() -> int:
    """The process's resident memory in bytes (``/proc/self/statm``; the
    peak from ``getrusage`` where there is no ``/proc``)."""
    try:
        with open("/proc/self/statm", "rb") as handle:
            return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _cgroup_limit() -> int | None:
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            with open(path, encoding="ascii") as handle:
                text = handle.read().strip()
        except OSError:
            continue
        if text.isdigit():
            return int(text)
    return None


def default_max_memory() -> int | None:
    """3/4 of the physical memory, or of the cgroup's limit if that is lower
    (None where neither is known)."""
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        physical = None
    limits = [v for v in (physical, _cgroup_limit()) if v is not None and v > 0]
    return min(limits) * 3 // 4 if limits else None


def default_budget() -> Budget:
    """The budget when none is given: :func:`default_max_memory`, no timeout."""
    return Budget(default_max_memory(), None)


_ACTIVE: contextvars.ContextVar[Budget | None] = contextvars.ContextVar("circa_verify_budget", default=None)


def current() -> Budget | None:
    """The budget in force, if any."""
    return _ACTIVE.get()


@contextlib.contextmanager
def active(budget: Budget) -> Iterator[Budget]:
    """Make ``budget`` the one :func:`checkpoint` polls while the block runs;
    a ``MemoryError`` inside it becomes :class:`ResourceLimitReached`."""
    token = _ACTIVE.set(budget)
    try:
        yield budget
    except MemoryError:
        raise ResourceLimitReached("memory", "Python could not allocate more memory", "the search was under way",
                                   time.monotonic() - budget.started) from None
    finally:
        _ACTIVE.reset(token)


def checkpoint(done: int, what: str) -> None:
    """Poll the budget in force (nothing happens without one)."""
    budget = _ACTIVE.get()
    if budget is not None:
        budget.poll(done, what)


_SIZE_UNITS = {"": 1, "b": 1, "k": 1 << 10, "kb": 1000, "kib": 1 << 10, "m": 1 << 20, "mb": 1000 ** 2,
               "mib": 1 << 20, "g": 1 << 30, "gb": 1000 ** 3, "gib": 1 << 30, "t": 1 << 40, "tb": 1000 ** 4,
               "tib": 1 << 40}


def parse_size(text: str) -> int:
    """A memory size: ``512M``, ``4G``, ``1.5GiB``, ``2000000`` (bytes);
    ``K``/``M``/``G``/``T`` alone are powers of 1024. ``ValueError`` says why.

    >>> parse_size("512M"), parse_size("1.5GiB"), parse_size("4GB")
    (536870912, 1610612736, 4000000000)
    """
    stripped = text.strip().lower().replace(" ", "")
    number = stripped.rstrip("abcdefghijklmnopqrstuvwxyz")
    unit = stripped[len(number):]
    if unit not in _SIZE_UNITS or not number or len(number) > 20:
        raise ValueError(f"not a memory size: {text!r} (write e.g. 512M, 4G or 1.5GiB)")
    try:
        value = float(number)
    except ValueError:
        raise ValueError(f"not a memory size: {text!r} (write e.g. 512M, 4G or 1.5GiB)") from None
    size = int(value * _SIZE_UNITS[unit])
    if size <= 0:
        raise ValueError(f"a memory size must be positive, not {text!r}")
    return size
