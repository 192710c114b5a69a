"""The certificate checker: small, separate, and without search.

SEMANTICS.md section 5. :func:`check_certificate` recomputes the sha256 of
the files a certificate names, reloads the plan, re-derives the response
bounds from the TAP loop on its own, and re-evaluates every local condition
of the latency engine's plan graph on explicit states (``world.World`` and
the certificate's cubes): initial states covered, nodes disjoint, each node's
rule right and no state ambiguous, ``D_max`` recomputed, every arc's image
covered by a stated arc, no arc to FAILURE, every stated ``L_min`` at most
what its definition allows from the stated arcs, every stated preemption
inequality true. It calls none of the verifier's search or bound code, so a
bug there cannot vouch for itself. Zone-engine certificates go to
:func:`circa_verify.zones.certcheck.check_zone_certificate`.

**Nothing false is valid** (INTERFACE.md section 4). Every field is either
recomputed and compared, the message naming the field and both values, or
informational: ``tool_version`` alone. An unknown or missing field is named.
The envelope: ``format``, ``tool``, ``engine``, ``files`` (paths and
sha256), each response bound's ``rule``, ``action``, ``R`` and ``stated``,
and ``synthesized`` only for a plan without a controller. The plan graph:
its ``kind`` and ``features``; per node ``id``, ``cubes``, ``rule``,
``ghost``, ``dmax``, ``dmax_source`` and ``initial`` (it holds an initial
state); the arcs stated are exactly the arcs the nodes' states take, each
once, with its ``why`` (``ghost-created`` into a pending ghost); one bound
per timed transition possibly enabled at a node, whose ``lmin`` is its
definition over the stated arcs (``W`` along enabling predecessors), whose
``dmax`` is the node's, and whose ``preempted`` and ``inequality`` text
are the test ``D_max < L_min``. (Format 2 dropped format 1's ``finest``,
how the engine built the graph, which no local condition can confirm.)

**A deliberate second copy.** Every definition of SEMANTICS.md sections 2
and 4 has one home, :mod:`circa_verify.semantics.definitions` (``R`` in
:mod:`circa_verify.semantics.bounds`), which the latency engine and the
explicit plan graph (:mod:`circa_verify.semantics.plangraph`, which the TAP
compiler reads) call. This module re-derives ``R``, ``D_max``, possibly
and necessarily enabled, the enabling-predecessor constraint on ``L_min``,
the preemption test and the arcs out of a node on its own, on purpose: a
certificate must not be checked by the code that made it. The two copies
are held together by ``tests/test_semantics_core.py``, which checks on
random plans that this module computes the core's ``R`` and ``D_max`` at
every node of the finest plan graph (a wrong one is rejected, naming the
core's value) and accepts exactly the core's ``L_min`` (none larger, and,
by ``tests/test_check_mutations.py``, none smaller); a
change to the semantics is made in the core and here, and that test fails
until both agree.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from ..language.errors import InputError
from ..language.limits import load_json_file, read_limited
from ..language.model import Kind, Plan
from ..language.plan import load_plan, plan_from_data
from ..language.times import parse_exact_text
from ..semantics.world import World
from ..zones.certcheck import zone_certificate_summary

__all__ = ["CheckResult", "check_certificate", "check_certificate_data", "fields", "same"]

FORMAT = "circa-verify certificate 2"


@dataclass(frozen=True)
class CheckResult:
    """``ok``, and a message naming the first failing condition (or a summary)."""

    ok: bool
    message: str


class _Invalid(Exception):
    pass


def _fail(message: str) -> None:
    raise _Invalid(message)


def _time(text: Any, what: str) -> Fraction | None:
    """A time of the certificate in the one exact JSON form (None: infinite)."""
    if text is None:
        return None
    try:
        return parse_exact_text(text)
    except ValueError:
        _fail(f"{what} is not an exact time: {text!r}")
    raise AssertionError("unreachable")


def _responses(plan: Plan) -> list[Fraction]:
    """``R_i`` re-derived from the loop (SEMANTICS.md section 2), on purpose
    without :mod:`circa_verify.semantics.bounds`."""
    rules = plan.rules or ()
    runtime = [plan.schedule.test_time + (plan.domain.transition(r.action).wcet or Fraction(0)) for r in rules]
    loop = list(plan.schedule.loop) or list(range(len(rules)))
    stated = dict(plan.response)
    result = []
    for i, rule in enumerate(rules):
        if rule.action in stated:
            result.append(stated[rule.action])
            continue
        where = [p for p, r in enumerate(loop) if r == i]
        if not where:
            _fail(f"rule {i} is not in the loop")
        worst = Fraction(0)
        for k, p in enumerate(where):
            q = where[k + 1] if k + 1 < len(where) else where[0] + len(loop)
            worst = max(worst, sum((runtime[loop[m % len(loop)]] for m in range(p, q)), Fraction(0)))
        result.append(worst + runtime[i])
    return result


def _load(path: Path) -> dict[str, Any]:
    data = load_json_file(str(path), "certificate",
                          hint="a certificate is the JSON file 'circa-verify PLAN.yaml --cert FILE' writes")
    if not isinstance(data, dict):
        raise InputError(f"{path}: not a JSON certificate (top level is not an object)")
    return data


def check_certificate(path: str) -> CheckResult:
    """Re-check the certificate at ``path`` against the files it names."""
    cert_path = Path(path)
    data = _load(cert_path)
    return check_certificate_data(data, cert_path.parent)


def check_certificate_data(data: dict[str, Any], base: Path) -> CheckResult:
    """Re-check certificate ``data`` whose relative paths start at ``base``."""
    try:
        message = _check(data, base)
    except _Invalid as invalid:
        return CheckResult(False, str(invalid))
    except (TypeError, KeyError, AttributeError, ValueError, IndexError, ZeroDivisionError) as error:
        # A field of the wrong shape: the certificate proves nothing (the safe
        # answer), and saying which field is more use than a traceback.
        detail = {KeyError: "a field is missing", TypeError: "a field has the wrong type",
                  AttributeError: "a field has the wrong type", ValueError: "a value is malformed",
                  IndexError: "an index is out of range", ZeroDivisionError: "a time is malformed"}[type(error)]
        return CheckResult(False, f"malformed certificate: {detail} ({error})")
    return CheckResult(True, message)


def fields(entry: Any, where: str, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict[str, Any]:
    """``entry`` as an object with exactly these fields (``optional`` may be
    absent): a missing or an unknown field is named. A certificate that
    ``check`` calls valid says nothing the checker has not recomputed."""
    if not isinstance(entry, dict):
        _fail(f"{where} is not an object")
    missing = [name for name in required if name not in entry]
    if missing:
        _fail(f"{where} has no field '{missing[0]}'")
    unknown = sorted(set(entry) - set(required) - set(optional))
    if unknown:
        _fail(f"{where} has the unknown field '{unknown[0]}'")
    return entry


def _json_equal(a: Any, b: Any) -> bool:
    """Equal as JSON: ``true`` is not ``1``, ``1.0`` is not ``1``."""
    return json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)


def same(where: str, field: str, stated: Any, recomputed: Any, why: str = "") -> None:
    """Fail unless a stated field is what the checker recomputes, naming both."""
    if not _json_equal(stated, recomputed):
        _fail(f"{where}: `{field}` is {json.dumps(stated)} but {why or 'the checker recomputes'} "
              f"{json.dumps(recomputed)}")


def _check(data: dict[str, Any], base: Path) -> str:
    if data.get("format") != FORMAT:
        _fail(f"unknown certificate format {data.get('format')!r} (expected {FORMAT!r})")
    fields(data, "the certificate", ("format", "tool", "tool_version", "engine", "files", "response_bounds", "evidence"),
           ("synthesized",))
    same("the certificate", "tool", data["tool"], "circa-verify", "the tool that writes certificates is")
    if not isinstance(data["tool_version"], str):  # informational: which release wrote it
        _fail("the certificate: `tool_version` is not a string")
    files = data.get("files")
    if not isinstance(files, dict) or "domain" not in files or "plan" not in files:
        _fail("the certificate names no domain and plan files")
    fields(files, "`files`", ("domain", "plan"))
    paths = {}
    for role in ("domain", "plan"):
        entry = fields(files[role], f"`files.{role}`", ("path", "sha256"))
        target = (base / entry["path"]).resolve()
        if not os.path.exists(target):   # os.path: a name too long (ENAMETOOLONG) does not exist
            _fail(f"stale: the {role} file {entry['path']} does not exist")
        try:
            digest = hashlib.sha256(read_limited(str(target), role)).hexdigest()
        except InputError as error:   # a device, a file too large to be a domain or plan
            _fail(f"the {role} file {entry['path']} cannot be read: {error.message}")
        if digest != entry.get("sha256"):
            _fail(f"stale: the {role} file {entry['path']} has changed (sha256 {digest[:12]}..., "
                  f"certificate says {str(entry.get('sha256'))[:12]}...)")
        paths[role] = target
    try:
        plan = load_plan(str(paths["plan"]))
    except InputError as error:
        _fail(f"the plan no longer loads: {error.message}")
    if Path(plan.domain.path).resolve() != paths["domain"]:
        _fail(f"the plan's domain is {plan.domain.path}, not the certificate's {files['domain']['path']}")
    if plan.rules is None:
        synthesized = data.get("synthesized")
        if not isinstance(synthesized, dict):
            _fail("the plan has no controller, and the certificate carries no synthesized one")
        fields(synthesized, "`synthesized`", ("controller", "schedule"))
        for i, rule in enumerate(synthesized["controller"] if isinstance(synthesized["controller"], list) else ()):
            cubes = rule.get("when") if isinstance(rule, dict) else None
            if isinstance(cubes, list) and any(cube in cubes[:k] for k, cube in enumerate(cubes)):
                _fail(f"`synthesized`: rule {i} states the same `when` cube twice")
        try:
            rebuilt = plan_from_data(dict(synthesized), plan.path, domain=plan.domain)
        except InputError as error:
            _fail(f"the synthesized controller in the certificate does not load: {error.message}")
        plan = Plan(path=plan.path, domain=plan.domain, rules=rebuilt.rules, schedule=rebuilt.schedule,
                    response=(), engine=plan.engine, certificate=plan.certificate, spans=plan.spans)
    elif "synthesized" in data:
        _fail("the certificate carries a synthesized controller (`synthesized`), but the plan has its own")
    engine = data.get("engine")
    if engine not in ("zone", "latency"):
        _fail(f"unknown engine {engine!r}")
    # the response bounds the certificate states are the plan's, for either engine
    responses = _responses(plan)
    stated = data.get("response_bounds", [])
    if not isinstance(stated, list):
        _fail("`response_bounds` is not a list")
    if len(stated) != len(responses):
        _fail(f"the certificate states {len(stated)} response bounds, the plan has {len(responses)} rules")
    given = dict(plan.response)
    for i, (entry, value) in enumerate(zip(stated, responses)):
        where = f"response bound {i}"
        fields(entry, where, ("rule", "action", "R", "stated"))
        if _time(entry.get("R"), f"R of rule {i}") != value:
            _fail(f"response bound of rule {i}: the certificate says {entry.get('R')}, the plan gives {value}")
        same(where, "rule", entry["rule"], i, "it is the bound of rule")
        action = (plan.rules or ())[i].action
        same(where, "action", entry["action"], action, "rule {i}'s action is".format(i=i))
        same(where, "stated", entry["stated"], action in given,
             "whether the plan states R for it (its `response` section) is")
    if engine == "zone":
        problem, summary = zone_certificate_summary(data, plan)
        if problem is not None:
            _fail(problem)
        return f"zone invariant: {summary}"
    return _check_plan_graph(plan, data.get("evidence") or {}, responses)


def _dwell(plan: Plan, world: World, states: list[tuple[int, ...]], rule: int | None, ghost: int | None,
           responses: list[Fraction]) -> tuple[Fraction | None, str]:
    """``D_max`` of a node and its source (SEMANTICS.md section 4), re-derived:
    the least of the rule's ``R``, each reliable's ``dmax`` where it is
    necessarily enabled (domain order) and the pending ghost's ``R``; a tie
    names the first, as the writer does."""
    rules = plan.rules or ()
    candidates: list[tuple[Fraction, str]] = []
    if rule is not None:
        candidates.append((responses[rule], f"R({rules[rule].action})"))
    for r in plan.domain.transitions:
        if r.kind is Kind.RELIABLE and r.max_delay is not None and all(world.enabled(r, s) for s in states):
            candidates.append((r.max_delay, f"dmax({r.name})"))
    if ghost is not None:
        candidates.append((responses[ghost], f"R({rules[ghost].action}) of the pending ghost"))
    best: tuple[Fraction, str] | None = None
    for candidate in candidates:
        if best is None or candidate[0] < best[0]:
            best = candidate
    return (None, "D_max (no rule applies)") if best is None else best


def _lmin_by_definition(dmin: Fraction, enabled: list[int], preds: dict[int, set[int]],
                        dwell: list[Fraction | None]) -> dict[int, Fraction]:
    """``L_min(t, n)`` over the stated arcs (SEMANTICS.md section 4), re-derived:
    ``W(n) = D_max(n) + max W(p)`` over the enabling predecessors ``p``
    (infinite on a cycle, downstream of one, or from an infinite dwell), and
    ``L_min(n)`` is ``dmin`` without predecessors, else
    ``max(0, dmin - max W(p))`` (0 if some ``W(p)`` is infinite)."""
    succs: dict[int, list[int]] = {n: [] for n in enabled}
    waiting = {n: len(preds[n]) for n in enabled}
    for n in enabled:
        for p in preds[n]:
            succs[p].append(n)
    order = [n for n in enabled if waiting[n] == 0]
    for n in order:  # Kahn: what is never reached lies on or after a cycle
        for m in succs[n]:
            waiting[m] -= 1
            if waiting[m] == 0:
                order.append(m)
    weight: dict[int, Fraction | None] = {n: None for n in enabled}
    for n in order:
        below = [weight[p] for p in preds[n]]
        d = dwell[n]
        weight[n] = None if d is None or any(w is None for w in below) else d + max(below, default=Fraction(0))  # type: ignore[type-var]
    result = {}
    for n in enabled:
        below = [weight[p] for p in preds[n]]
        if not below:
            result[n] = dmin
        elif any(w is None for w in below):
            result[n] = Fraction(0)
        else:
            result[n] = max(Fraction(0), dmin - max(below))  # type: ignore[type-var]
    return result


def _check_plan_graph(plan: Plan, evidence: dict[str, Any], responses: list[Fraction]) -> str:
    domain = plan.domain
    world = World(domain, plan.rules)
    fields(evidence, "the evidence", ("kind", "features", "nodes", "arcs", "bounds"))
    same("the evidence", "kind", evidence["kind"], "latency plan graph", "a latency certificate's evidence is")
    features = [[f.name, list(f.values)] for f in domain.features]
    if evidence.get("features") != features:
        _fail("the certificate's features are not the domain's")
    nodes = evidence.get("nodes", [])
    arcs = evidence.get("arcs", [])
    bounds = evidence.get("bounds", [])
    for name, value in (("nodes", nodes), ("arcs", arcs), ("bounds", bounds)):
        if not isinstance(value, list):
            _fail(f"the evidence's `{name}` is not a list")
    rules = plan.rules or ()
    owner: dict[tuple[tuple[int, ...], int | None], int] = {}
    members: list[list[tuple[int, ...]]] = []
    for k, node in enumerate(nodes):
        fields(node, f"node {k}", ("id", "cubes", "rule", "ghost", "dmax", "dmax_source", "initial"))
        if not _json_equal(node.get("id"), k):
            _fail(f"node {k} has id {node.get('id')}")
        ghost = node.get("ghost")
        if ghost is not None and not (isinstance(ghost, int) and not isinstance(ghost, bool) and 0 <= ghost < len(rules)):
            _fail(f"node {k}: no rule {ghost} for its ghost")
        if node["rule"] is not None and (isinstance(node["rule"], bool) or not isinstance(node["rule"], int)):
            _fail(f"node {k}: `rule` {json.dumps(node['rule'])} is not a rule index")
        states: list[tuple[int, ...]] = []
        if not isinstance(node["cubes"], list):
            _fail(f"node {k}: `cubes` is not a list")
        for cube in node["cubes"]:
            if not isinstance(cube, dict):
                _fail(f"node {k}: a cube is not an object")
            choices = []
            for f in domain.features:
                values = cube.get(f.name, list(f.values))
                unknown = [v for v in values if v not in f.values]
                if unknown:
                    _fail(f"node {k}: {f.name} has no value {unknown[0]}")
                choices.append([f.values.index(v) for v in values])
            unknown_features = set(cube) - {f.name for f in domain.features}
            if unknown_features:
                _fail(f"node {k}: no feature {sorted(unknown_features)[0]}")
            for state in itertools.product(*choices):
                key = (tuple(state), ghost)
                if key in owner:
                    _fail(f"nodes {owner[key]} and {k} overlap at {world.describe(key[0])}")
                owner[key] = k
                states.append(tuple(state))
        if not states:
            _fail(f"node {k} holds no state")
        members.append(states)
    # rule, ambiguity, dwell
    dwell: list[Fraction | None] = []
    initial_states = set(world.initial_states())
    for k, node in enumerate(nodes):
        for s in members[k]:
            if world.rule_of(s) != node.get("rule"):
                _fail(f"node {k} states rule {node.get('rule')}, but rule {world.rule_of(s)} applies "
                      f"in {world.describe(s)}")
            if world.ambiguity(s) is not None:
                a, b = world.ambiguity(s)  # type: ignore[misc]
                _fail(f"node {k} holds an ambiguous state ({world.describe(s)}: rules {a} and {b})")
        d, source = _dwell(plan, world, members[k], node.get("rule"), node.get("ghost"), responses)
        if _time(node.get("dmax"), f"D_max of node {k}") != d:
            _fail(f"node {k}: the certificate says D_max = {node.get('dmax')}, the definition gives "
                  f"{'inf' if d is None else d}")
        same(f"node {k}", "dmax_source", node["dmax_source"], source, "D_max comes from")
        initial = node.get("ghost") is None and any(s in initial_states for s in members[k])
        if node["initial"] is not initial:
            _fail(f"node {k}: `initial` is {json.dumps(node['initial'])} but the node holds "
                  f"{'an' if initial else 'no'} initial state")
        dwell.append(d)
    # initial states
    for s in sorted(initial_states):
        if (s, None) not in owner:
            _fail(f"initial state {world.describe(s)} is in no node")
    # arcs
    stated_arcs: dict[tuple[int, str, str, int], str] = {}
    for number, a in enumerate(arcs):
        fields(a, f"arc {number}", ("source", "target", "transition", "kind", "why"))
        if a.get("target") is None:
            _fail(f"arc {a.get('transition')} from node {a.get('source')} goes to FAILURE")
        for end in ("source", "target"):
            if not (isinstance(a.get(end), int) and not isinstance(a.get(end), bool) and 0 <= a[end] < len(nodes)):
                _fail(f"arc {a.get('transition')}: no node {a.get(end)}")
        key = (a["source"], a["transition"], a["kind"], a["target"])
        if key in stated_arcs:
            _fail(f"arc {number}: the arc {a['transition']} ({a['kind']}) from node {a['source']} to node "
                  f"{a['target']} is stated twice")
        stated_arcs[key] = a["why"]
    # bounds: stated L_min and preemption per (t, node), one per possibly enabled timed transition
    timed = [t for t in domain.transitions if not t.volitional and t.dmin > 0]
    possibly = {(t.name, k): any(world.enabled(t, s) for s in members[k]) for t in timed for k in range(len(nodes))}
    lmin: dict[tuple[str, int], Fraction] = {}
    for number, b in enumerate(bounds):
        fields(b, f"bound {number}", ("transition", "node", "lmin", "dmax", "preempted", "inequality"))
        key = (b.get("transition"), b.get("node"))
        if isinstance(key[1], bool) or key not in possibly:
            _fail(f"bound {number}: L_min({key[0]}) at node {key[1]} is stated, but there is no such timed "
                  f"transition or node")
        if not possibly[key]:
            _fail(f"bound {number}: L_min({key[0]}) at node {key[1]} is stated, but {key[0]} is enabled in no "
                  f"state of node {key[1]}")
        if key in lmin:
            _fail(f"bound {number}: L_min({key[0]}) at node {key[1]} is stated twice")
        value = _time(b.get("lmin"), f"L_min({key[0]}) at node {key[1]}")
        if value is None:
            _fail(f"L_min({key[0]}) at node {key[1]} is infinite")
        lmin[key] = value  # type: ignore[assignment]
    for t in timed:
        for k in range(len(nodes)):
            if possibly[(t.name, k)] and (t.name, k) not in lmin:
                _fail(f"no L_min({t.name}) stated at node {k}, where {t.name} is possibly enabled")
    for (name, k), value in lmin.items():
        t = domain.transition(name)
        if value > t.dmin:
            _fail(f"L_min({name}) at node {k} is {value}, above dmin({name}) = {t.dmin}")
    for source, label, kind, target in stated_arcs:
        for t in timed:
            if (label == t.name and kind == t.kind.value) or not possibly[(t.name, source)]:
                continue
            if (t.name, target) not in lmin:
                continue
            d = dwell[source]
            allowed = Fraction(0) if d is None else max(Fraction(0), lmin[(t.name, source)] - d)
            if lmin[(t.name, target)] > allowed:
                _fail(f"L_min({t.name}) at node {target} is {lmin[(t.name, target)]}, but the arc "
                      f"{label} from node {source} allows at most {allowed}")
    for t in timed:
        enabled = [k for k in range(len(nodes)) if possibly[(t.name, k)]]
        preds: dict[int, set[int]] = {k: set() for k in enabled}
        for source, label, kind, target in stated_arcs:
            if possibly[(t.name, source)] and possibly[(t.name, target)] and not (label == t.name and kind == t.kind.value):
                preds[target].add(source)
        for k, value in _lmin_by_definition(t.dmin, enabled, preds, dwell).items():
            if lmin[(t.name, k)] != value:
                _fail(f"L_min({t.name}) at node {k} is {lmin[(t.name, k)]}, but its definition over the stated "
                      f"arcs gives {value}")
    preempted: dict[tuple[str, int], bool] = {}
    for number, b in enumerate(bounds):
        name, k = b["transition"], b["node"]
        d, value = dwell[k], lmin[(name, k)]
        where = f"bound {number} (L_min({name}) at node {k})"
        if _time(b["dmax"], f"D_max of {where}") != d:
            same(where, "dmax", b["dmax"], None if d is None else str(d), f"node {k}'s D_max is")
        flag = d is not None and d < value
        if b["preempted"] is True and not flag:
            _fail(f"preemption of {name} at node {k} is false: D_max = "
                  f"{'inf' if d is None else d} is not < L_min = {value}")
        same(where, "preempted", b["preempted"], flag, f"D_max = {'inf' if d is None else d} < L_min = {value} is")
        relation = "<" if flag else ">="
        same(where, "inequality", b["inequality"], f"D_max = {'inf' if d is None else d} {relation} L_min = {value}",
             "the inequality of its D_max and L_min is")
        preempted[(name, k)] = flag

    # every arc's image is covered, and every stated arc is one
    needed: dict[tuple[int, str, str, int], str] = {}

    def need(source: int, label: str, kind: str, succ: tuple[int, ...], ghost: int | None, why: str) -> None:
        target = owner.get((succ, ghost))
        if target is None:
            _fail(f"{label} from node {source} reaches {world.describe(succ)}"
                  f"{'' if ghost is None else f' (ghost {ghost})'}, which is in no node ({why})")
        if (source, label, kind, target) not in stated_arcs:
            _fail(f"the arc {label} from node {source} to node {target} is not stated")
        needed[(source, label, kind, target)] = "ghost-created" if why == "a pending ghost" else ""

    for k, node in enumerate(nodes):
        ghost = node.get("ghost")
        for s in members[k]:
            rule = world.rule_of(s)
            for t in domain.transitions:
                if t.volitional or not world.enabled(t, s):
                    continue
                if t.dmin > 0 and preempted.get((t.name, k)):
                    continue
                for succ in world.outcomes(t, s):
                    if succ is None:
                        _fail(f"{t.name} is not preempted at node {k} and goes to FAILURE from {world.describe(s)}")
                    if ghost is not None:
                        need(k, t.name, t.kind.value, succ, ghost, "ghost kept")
                        continue
                    need(k, t.name, t.kind.value, succ, None, "")
                    if rule is not None and world.rule_of(succ) != rule:
                        need(k, t.name, t.kind.value, succ, rule, "a pending ghost")
            acting = rule if ghost is None else ghost
            if acting is None:
                continue
            action = domain.transition(rules[acting].action)
            kind = "action" if ghost is None else "ghost"
            if not world.enabled(action, s):
                _fail(f"{'the ghost of ' if ghost is not None else ''}{action.name} is inappropriate at node {k} "
                      f"({world.describe(s)})")
            for succ in world.outcomes(action, s):
                if succ is None:
                    _fail(f"{action.name} goes to FAILURE from node {k}")
                need(k, action.name, kind, succ, None, kind)
    for number, a in enumerate(arcs):
        key = (a["source"], a["transition"], a["kind"], a["target"])
        if key not in needed:
            _fail(f"arc {number}: {a['transition']} ({a['kind']}) from node {a['source']} to node {a['target']} "
                  f"is stated, but no state of node {a['source']} takes it there")
        if a["why"] != needed[key]:
            _fail(f"arc {number}: `why` is {json.dumps(a['why'])} but the checker recomputes {json.dumps(needed[key])} "
                  f"(\"ghost-created\": the arc leaves rule {nodes[a['target']].get('ghost')}'s action pending)")
    inequalities = sum(preempted.values())
    return (f"{_counted(len(nodes), 'node')}, {_counted(len(stated_arcs), 'arc')}, "
            f"{_counted(inequalities, 'preemption inequality', 'preemption inequalities')} and "
            f"{_counted(len(lmin), 'L_min bound')} checked")


def _counted(n: int, one: str, many: str | None = None) -> str:
    """``1 arc``, ``2 arcs``."""
    return f"{n} {one if n == 1 else (many or one + 's')}"
