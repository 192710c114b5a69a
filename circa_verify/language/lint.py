"""``circa-verify lint``: load a domain or plan file and summarize it.

INTERFACE.md section 3. The summary is the user's first check of a model:
features with their domains (declared or inferred), the number of states
and of initial states, transitions by kind with their delay bounds, goals,
and for a plan its rules, loop and response bounds (SEMANTICS.md section 2,
from :func:`circa_verify.semantics.bounds.rule_timings`). :func:`lint_file` computes,
:func:`render_lint` only prints.
"""

from __future__ import annotations

import difflib
import os
import re
from dataclasses import dataclass

from ..semantics.bounds import RuleTiming, default_loop, rule_timings
from .errors import InputError
from .grammar import load_domain
from .model import Domain, Kind, Plan, conjunction_text
from .plan import load_plan
from .times import format_time

__all__ = ["LintReport", "lint_file", "lint_domain", "lint_plan", "render_lint", "lint_data", "count_initial_states",
           "unused_features", "feature_warnings",
           "DOMAIN_SUFFIXES", "PLAN_SUFFIXES"]

DOMAIN_SUFFIXES = (".circa",)
PLAN_SUFFIXES = (".yaml", ".yml")

_KIND_ORDER = (Kind.EVENT, Kind.TEMPORAL, Kind.RELIABLE, Kind.ACTION)
_KIND_PLURAL = {
    Kind.EVENT: ("event", "events"),
    Kind.TEMPORAL: ("temporal", "temporals"),
    Kind.RELIABLE: ("reliable temporal", "reliable temporals"),
    Kind.ACTION: ("action", "actions"),
}


@dataclass(frozen=True)
class LintReport:
    """What lint found in one file: the domain, and the plan if it was one.

    ``states`` is the product of the domain sizes, ``initial_states`` the
    number of states satisfying INITIAL (all of them without it);
    ``timings`` are the plan's per-rule runtimes and response bounds;
    ``unused_features`` are declared features no literal mentions (they only
    multiply the state count), ``idle_actions`` actions no rule does.
    """

    path: str
    domain: Domain
    states: int
    initial_states: int
    plan: Plan | None = None
    timings: tuple[RuleTiming, ...] = ()
    loop: tuple[int, ...] = ()
    unused_features: tuple[str, ...] = ()
    idle_actions: tuple[str, ...] = ()
    #: likely typos among inferred features: ``file:line:col: warning: ...``
    warnings: tuple[str, ...] = ()


def count_initial_states(domain: Domain) -> int:
    """States satisfying the INITIAL conjunction, counted per feature (no
    enumeration: unmentioned features range over their whole domain)."""
    count = 1
    for feature in domain.features:
        allowed = frozenset(feature.values)
        for literal in domain.initial:
            if literal.feature == feature.name:
                allowed &= literal.allowed
        count *= len(allowed)
    return count


def unused_features(domain: Domain) -> tuple[str, ...]:
    """Features that no INITIAL, GOALS, precondition or outcome mentions."""
    used = {lit.feature for lit in domain.initial + domain.goals}
    for transition in domain.transitions:
        used.update(lit.feature for lit in transition.pre)
        for outcome in transition.outcomes:
            used.update(feature for feature, _ in outcome.assignments)
    return tuple(f.name for f in domain.features if f.name not in used)


def feature_warnings(domain: Domain) -> tuple[str, ...]:
    """Likely typos a domain without FEATURES cannot reject: an inferred
    feature whose name is close to an earlier feature's (``emergncy`` after
    ``emergency``). A misspelt name in an outcome, INITIAL or GOALS makes a
    new feature instead of an error (INTERFACE.md section 1, inference)."""
    warnings = []
    for position, feature in enumerate(domain.features):
        if feature.declared:
            continue
        # numbered families (valve-1, valve-2) differ on purpose
        shape = re.sub(r"\d+", "#", feature.name)
        earlier = [f.name for f in domain.features[:position] if re.sub(r"\d+", "#", f.name) != shape]
        close = difflib.get_close_matches(feature.name, earlier, n=1, cutoff=0.8)
        if close:
            where = f"{feature.span}: warning: " if feature.span else f"{domain.path}: warning: "
            warnings.append(f"{where}feature {feature.name} is inferred and close to {close[0]}: a typo? "
                            f"(declare FEATURES to make unknown names errors)")
    return tuple(warnings)


def lint_domain(domain: Domain, path: str | None = None) -> LintReport:
    return LintReport(path or domain.path, domain, domain.state_count(), count_initial_states(domain),
                      unused_features=unused_features(domain), warnings=feature_warnings(domain))


def lint_plan(plan: Plan) -> LintReport:
    domain = plan.domain
    timings: tuple[RuleTiming, ...] = ()
    loop: tuple[int, ...] = ()
    if plan.rules is not None and plan.rules:
        timings = rule_timings(domain, plan.rules, plan.schedule, dict(plan.response))
        loop = plan.schedule.loop or default_loop(len(plan.rules))
    idle: tuple[str, ...] = ()
    if plan.rules is not None:
        done = {rule.action for rule in plan.rules}
        idle = tuple(t.name for t in domain.actions if t.name not in done)
    return LintReport(plan.path, domain, domain.state_count(), count_initial_states(domain), plan, timings, loop,
                      unused_features(domain), idle, feature_warnings(domain))


def lint_file(path: str) -> LintReport:
    """Load ``path`` (a ``.circa`` domain or a ``.yaml``/``.yml`` plan, by
    suffix) with every check, and summarize it."""
    suffix = os.path.splitext(path)[1].lower()
    if suffix in DOMAIN_SUFFIXES:
        return lint_domain(load_domain(path), path)
    if suffix in PLAN_SUFFIXES:
        return lint_plan(load_plan(path))
    raise InputError(f"cannot lint {path}: not a domain (.circa) or plan (.yaml, .yml) file")


# ---------------------------------------------------------------------------
# rendering


def _bounds(transition) -> str:
    kind = transition.kind
    if kind is Kind.EVENT:
        return "delay [0, inf)"
    if kind is Kind.TEMPORAL:
        return f"delay [{format_time(transition.min_delay)}, inf)"
    if kind is Kind.RELIABLE:
        return f"delay [{format_time(transition.min_delay)}, {format_time(transition.max_delay)}]"
    return f"worst-case exec time {format_time(transition.wcet)}"


def _outcomes(transition) -> str:
    if len(transition.outcomes) == 1:
        outcome = transition.outcomes[0]
        return "failure" if outcome.failure else str(outcome)
    return "(ONE-OF " + " ".join(str(o) for o in transition.outcomes) + ")"


def _plural(count: int, word: str, words: str | None = None) -> str:
    return f"{count} {word if count == 1 else (words or word + 's')}"


def render_lint(report: LintReport) -> str:
    """The lint summary as text (one file)."""
    domain = report.domain
    out: list[str] = []
    if report.plan is not None:
        out.append(f"plan {report.plan.path}")
    out.append(f"domain {domain.name or '(unnamed)'} ({domain.path})")

    declared = all(f.declared for f in domain.features)
    inferred = [f for f in domain.features if not f.declared]
    how = "declared" if declared else ("inferred from use" if len(inferred) == len(domain.features) else "mixed")
    out.append(f"  features: {len(domain.features)} ({how})")
    width = max((len(f.name) for f in domain.features), default=0)
    for feature in domain.features:
        mark = "" if feature.declared else "  (inferred)"
        if feature.name in report.unused_features:
            mark += "  (unused: no transition mentions it)"
        kind = "  boolean" if feature.is_boolean else ""
        out.append(f"    {feature.name.ljust(width)} : {' '.join(feature.values)}{kind}{mark}")

    if domain.has_initial:
        initial = f"{report.initial_states} satisfy INITIAL {conjunction_text(domain.initial)}"
    else:
        initial = f"{report.initial_states} (no INITIAL: every state is initial)"
    out.append(f"  states: {report.states}; initial: {initial}")

    counts = [(_KIND_PLURAL[k], len(domain.by_kind(k))) for k in _KIND_ORDER]
    out.append(f"  transitions: {len(domain.transitions)} ("
               + ", ".join(_plural(n, one, many) for (one, many), n in counts) + ")")
    for kind in _KIND_ORDER:
        group = domain.by_kind(kind)
        if not group:
            continue
        out.append(f"    {_KIND_PLURAL[kind][1]}:")
        name_width = max(len(t.name) for t in group)
        for transition in group:
            out.append(f"      {transition.name.ljust(name_width)}  {_bounds(transition)}")
            out.append(f"      {' ' * name_width}  pre {conjunction_text(transition.pre)} -> {_outcomes(transition)}")
    if domain.goals:
        out.append(f"  goals: {conjunction_text(domain.goals)}")
    else:
        out.append("  goals: none")

    plan = report.plan
    if plan is not None:
        if plan.rules is None:
            out.append("  controller: none (verification synthesizes one first)")
        else:
            out.append(f"  rules: {len(plan.rules)}")
            by_rule = {t.rule: t for t in report.timings}
            for rule in plan.rules:
                out.append(f"    {rule.index}: {rule.describe_test()} -> {rule.action}")
                timing = by_rule.get(rule.index)
                if timing is not None:
                    stated = " (stated in the plan)" if timing.stated else " (max separation + runtime)"
                    out.append(f"       runtime {format_time(timing.runtime)}, max separation "
                               f"{format_time(timing.max_separation)}, R {format_time(timing.response)}{stated}")
            if plan.rules:
                default = "" if plan.schedule.loop else " (default: each rule once)"
                out.append(f"  loop: [{', '.join(str(i) for i in report.loop)}]{default}")
            if report.idle_actions:
                out.append(f"  actions no rule does: {', '.join(report.idle_actions)}")
        out.append(f"  test time: {format_time(plan.schedule.test_time)}")
        if plan.response:
            out.append("  stated response bounds: "
                       + ", ".join(f"{a} {format_time(r)}" for a, r in plan.response))
        out.append(f"  engine: {plan.engine or 'latency (default)'}")
        out.append(f"  certificate: {plan.certificate or 'none named'}")
    out.extend(report.warnings)
    return "\n".join(out)


def _time_data(value) -> str | None:
    return None if value is None else str(value)


def lint_data(report: LintReport) -> dict:
    """The lint summary as JSON-ready data (``--format json``): the same
    facts as :func:`render_lint`, times as exact strings."""
    domain = report.domain
    data: dict = {
        "file": report.path,
        "domain": {"name": domain.name, "path": domain.path},
        "features": [{"name": f.name, "values": list(f.values), "declared": f.declared,
                      "unused": f.name in report.unused_features} for f in domain.features],
        "states": report.states,
        "initial_states": report.initial_states,
        "initial": conjunction_text(domain.initial) if domain.has_initial else None,
        "transitions": [{"name": t.name, "kind": t.kind.value, "min_delay": _time_data(t.min_delay),
                         "max_delay": _time_data(t.max_delay), "wcet": _time_data(t.wcet),
                         "pre": conjunction_text(t.pre), "post": _outcomes(t),
                         "line": t.span.line if t.span else None} for t in domain.transitions],
        "goals": conjunction_text(domain.goals) if domain.goals else None,
        "warnings": list(report.warnings),
    }
    plan = report.plan
    if plan is not None:
        by_rule = {t.rule: t for t in report.timings}
        data["plan"] = {
            "rules": None if plan.rules is None else [
                {"index": r.index, "test": r.describe_test(), "action": r.action,
                 **({"runtime": str(by_rule[r.index].runtime), "max_separation": str(by_rule[r.index].max_separation),
                     "response": str(by_rule[r.index].response), "stated": by_rule[r.index].stated}
                    if r.index in by_rule else {})}
                for r in plan.rules],
            "loop": list(report.loop),
            "test_time": str(plan.schedule.test_time),
            "idle_actions": list(report.idle_actions),
            "engine": plan.engine or "latency",
            "certificate": plan.certificate,
        }
    return data
