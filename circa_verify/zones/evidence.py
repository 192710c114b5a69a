"""The zone engine's evidence: the reachable symbolic states as an
inductive invariant (INTERFACE.md section 4, SEMANTICS.md section 5).

JSON-ready and deterministic: each stored zone is written over the logical
clocks of section 3 (``x(t)``, ``y``, ``z``; the engine's swapped episode
clocks are renamed back), as the list of its finite bounds
``[left, right, "<=" | "<", value]`` meaning ``left - right <= value``, with
``"0"`` the reference clock and exact values in seconds as strings
(``"29999/1000"``); ``0 - x <= 0`` (every clock is non-negative) is left
implicit. States are sorted.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import numpy as np

from ..semantics.closedloop import ClosedLoop, Location
from . import dbm

__all__ = ["zone_evidence", "logical_permutation"]

FORMAT = "circa-verify zone invariant 1"


def logical_permutation(loop: ClosedLoop, location: Location) -> list[int]:
    """``perm[k]`` = the engine clock playing logical clock ``k`` (0 first)."""
    perm = list(range(len(loop.clocked) + 1))
    if loop.episode is not None:
        perm += [loop.y_clock(location), loop.z_clock(location)]
    return perm


def _names(loop: ClosedLoop) -> list[str]:
    return ["0"] + [f"x({t.name})" for t in loop.clocked] + (["y", "z"] if loop.episode else [])


def _zone_rows(loop: ClosedLoop, location: Location, zone: np.ndarray) -> list[list[str]]:
    names = _names(loop)
    perm = logical_permutation(loop, location)
    rows = []
    for i, pi in enumerate(perm):
        for j, pj in enumerate(perm):
            if i == j:
                continue
            code = int(zone[pi, pj])
            if code >= dbm.INF or (i == 0 and code == dbm.LE_ZERO):
                continue  # no bound, or just "clock >= 0"
            value = Fraction(code >> 1, loop.scale)
            rows.append([names[i], names[j], "<=" if code & 1 else "<", str(value)])
    return rows


def zone_evidence(loop: ClosedLoop, stored: dict[Location, list[np.ndarray]]) -> dict[str, Any]:
    world = loop.world
    entries = []
    for location, zones in stored.items():
        state, ghost, _ = location
        for zone in zones:
            entries.append({
                "state": dict(world.decode(state)),
                "ghost": ghost,
                "zone": _zone_rows(loop, location, zone),
            })
    unique = {}
    for entry in entries:
        key = (tuple(entry["state"].items()), -1 if entry["ghost"] is None else entry["ghost"], repr(entry["zone"]))
        unique[key] = entry
    ordered = [unique[k] for k in sorted(unique)]
    return {
        "format": FORMAT,
        "semantics": "SEMANTICS.md section 3",
        "clocks": _names(loop)[1:],
        "response": [str(r) for r in loop.response],
        "symbolic_states": ordered,
    }
