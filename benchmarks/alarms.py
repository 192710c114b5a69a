"""The alarms family of issue 4, as the older scripts import it: a thin
wrapper over :mod:`circa_verify.language.families` (the one generator).

Kept only for ``tests/test_latency.py``, which imports it by this name;
new code should call :func:`circa_verify.language.families.alarms` or
:func:`~circa_verify.language.families.load_member` directly.
"""

from __future__ import annotations

from fractions import Fraction

from circa_verify.language import families
from circa_verify.model import Plan


def alarms_text(n: int, deadline: Fraction | int | str, wcet: str = "1") -> str:
    """The domain text of the family member with ``n`` alarms."""
    return families.alarms(n, deadline, wcet=wcet)[0]


def alarms_plan(n: int, deadline: Fraction | int | str, wcet: str = "1") -> Plan:
    """The member with ``n`` alarms and its controller: rule k tests alarm k
    on and every lower alarm not on."""
    return families.load_member("alarms", n, deadline, wcet=wcet)
