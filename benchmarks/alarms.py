"""The alarms family of issue 4: N alarms that may each ring once
(off -> on -> handled), each missed after a deadline, one answer action per
alarm, and a controller serving the lowest-numbered ringing alarm."""

from __future__ import annotations

from fractions import Fraction

from circa_verify.language.grammar import parse_domain
from circa_verify.language.model import Plan
from circa_verify.language.plan import plan_from_data


def alarms_text(n: int, deadline: Fraction | int, wcet: str = "1") -> str:
    """The domain text of the family member with ``n`` alarms."""
    lines = ["FEATURES"]
    lines += [f"  alarm-{k}: off on handled" for k in range(1, n + 1)]
    lines.append("INITIAL (" + " ".join(f"(alarm-{k} off)" for k in range(1, n + 1)) + ")")
    for k in range(1, n + 1):
        lines += [
            f"EVENT ring-{k}", f"  PRECONDS: ((alarm-{k} off))", f"  POSTCONDS: ((alarm-{k} on))",
            f"TEMPORAL miss-{k}", f"  PRECONDS: ((alarm-{k} on))", "  POSTCONDS: ((failure T))",
            f"  MIN-DELAY: {deadline} [seconds]",
            f"ACTION answer-{k}", f"  PRECONDS: ((alarm-{k} on))", f"  POSTCONDS: ((alarm-{k} handled))",
            f"  WORST-CASE-EXEC-TIME: {wcet} [seconds]",
        ]
    return "\n".join(lines) + "\n"


def alarms_plan(n: int, deadline: Fraction | int, wcet: str = "1") -> Plan:
    """The plan: rule k tests alarm k on and every lower alarm not on."""
    domain = parse_domain(alarms_text(n, deadline, wcet), f"alarms-{n}.circa")
    controller = []
    for k in range(1, n + 1):
        when = {f"alarm-{j}": {"not": "on"} for j in range(1, k)}
        when[f"alarm-{k}"] = "on"
        controller.append({"when": when, "do": f"answer-{k}"})
    return plan_from_data({"domain": f"alarms-{n}.circa", "controller": controller}, f"alarms-{n}.yaml", domain=domain)
