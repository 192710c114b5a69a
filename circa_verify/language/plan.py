"""Plan files: a domain, a controller (TAPs), a schedule, response bounds.

INTERFACE.md section 2; SEMANTICS.md section 2 (the response bound ``R``).
The YAML is composed, never constructed: a safe loader builds nodes (with
their line and column), and this module reads every scalar from its text,
so ``off``/``on``/``yes``/``no``/``T``/``nil`` stay the symbols they spell
and ``29999ms`` or ``0.1`` never pass through a float. Every problem is an
:class:`~circa_verify.language.errors.InputError` at the YAML line and column.

The response bounds themselves are computed by :mod:`circa_verify.semantics.bounds`
only; this module checks that a stated ``R`` is not below the rule's runtime.
"""

from __future__ import annotations

import os
import re
from fractions import Fraction
from typing import Any, Mapping, Sequence

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from ..semantics.bounds import rule_runtimes, rule_timings
from .errors import InputError, did_you_mean, shown_line
from .limits import MAX_INTEGER_DIGITS, MAX_NESTING, read_user_file
from .grammar import load_domain
from .model import Domain, Kind, Literal, Plan, Rule, Schedule, SourceLocation, canon_name, canon_value
from .times import UNITS, format_time, parse_decimal, split_time_text, unit_factor

__all__ = ["load_plan", "plan_from_data", "plan_from_text", "PlanLoader", "ENGINES", "PLAN_KEYS"]

#: The engines a plan may name (INTERFACE.md section 3).
ENGINES: tuple[str, ...] = ("latency", "zone", "exact")
#: The top-level keys of a plan file.
PLAN_KEYS: tuple[str, ...] = ("domain", "controller", "schedule", "response", "engine", "certificate")
_RULE_KEYS = ("when", "do")
_SCHEDULE_KEYS = ("test-time", "loop")

_BOOL_TAG = "tag:yaml.org,2002:bool"
_STANDARD_TAGS = {
    "tag:yaml.org,2002:str", "tag:yaml.org,2002:int", "tag:yaml.org,2002:float", "tag:yaml.org,2002:null",
    "tag:yaml.org,2002:timestamp", "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map", _BOOL_TAG,
    "tag:yaml.org,2002:value", "tag:yaml.org,2002:merge",
}
_INDEX = re.compile(r"\s*[+-]?\d+\s*")
_YAML_LINES = re.compile("\r\n|[\n\r\x85\u2028\u2029]")


class PlanLoader(yaml.SafeLoader):
    """A safe loader whose implicit resolvers leave ``off``, ``on``, ``yes``,
    ``no``, ``true``, ``false`` (and ``T``, ``nil``) plain strings."""

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag != _BOOL_TAG]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }


class _ExactScalar(ScalarNode):
    """A scalar built from Python data by :func:`plan_from_data` (no mark)."""

    def __init__(self, value: Any) -> None:
        super().__init__("tag:yaml.org,2002:str", _scalar_text(value))
        self.exact = value


def _scalar_text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "T" if value else "nil"
    if isinstance(value, Fraction):
        return format_time(value).replace(" ", "")
    return str(value)


def _to_node(data: Any) -> Node:
    if isinstance(data, Mapping):
        return MappingNode("tag:yaml.org,2002:map", [(_to_node(k), _to_node(v)) for k, v in data.items()])
    if isinstance(data, (list, tuple)):
        return SequenceNode("tag:yaml.org,2002:seq", [_to_node(item) for item in data])
    return _ExactScalar(data)


# ---------------------------------------------------------------------------
# public entry points


def load_plan(path: str) -> Plan:
    """Read a plan file (UTF-8 YAML) and its domain; validate every field.

    >>> import tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> with open(os.path.join(folder, "d.circa"), "w") as f:
    ...     _ = f.write("ACTION a POSTCONDS: ((x T)) WORST-CASE-EXEC-TIME: 500 [ms]")
    >>> with open(os.path.join(folder, "p.yaml"), "w") as f:
    ...     _ = f.write("domain: d.circa\\ncontroller:\\n  - when: {x: nil}\\n    do: a\\n")
    >>> plan = load_plan(os.path.join(folder, "p.yaml"))
    >>> plan.rules[0].describe_test(), plan.rules[0].action
    ('(x nil)', 'a')
    """
    path = str(path)
    return plan_from_text(read_user_file(path, "plan", shown_line), path)


def plan_from_text(text: str, path: str, *, domain: Domain | None = None) -> Plan:
    """Build a plan from the text of a plan file, as :func:`load_plan` reads
    it from ``path`` (for generated plans, e.g. the scaled families). Pass
    ``domain`` to use an already loaded domain instead of the file the plan
    names."""
    lines = _YAML_LINES.split(text)  # the line breaks PyYAML counts
    node = _compose(text, path, lines)
    return _PlanReader(path, lines).read(node, domain)


def plan_from_data(data: Mapping[str, Any], path: str, *, domain: Domain | None = None) -> Plan:
    """Build a plan from Python data shaped like a plan file (for tools that
    write plans, e.g. the synthesizer). ``path`` is where the plan lives:
    ``domain`` in ``data`` is relative to it. Pass ``domain`` to use an
    already loaded domain (the ``domain`` key may then be left out).
    Times may be :class:`~fractions.Fraction` seconds. Errors carry no
    line (there is no text), but the same checks apply.
    """
    if not isinstance(data, Mapping):
        raise InputError("a plan is a mapping of keys: " + ", ".join(PLAN_KEYS))
    return _PlanReader(path, []).read(_to_node(dict(data)), domain)


# ---------------------------------------------------------------------------
# YAML text -> nodes


def _compose(text: str, path: str, lines: Sequence[str]) -> Node | None:
    loader = None
    try:
        loader = PlanLoader(text)
        node = loader.get_single_node()
        _check_depth(node, path, lines)
        return node
    except yaml.MarkedYAMLError as error:
        mark = error.problem_mark or error.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        problem = error.problem or error.context or "malformed YAML"
        context = f" ({error.context})" if error.context and error.problem else ""
        raise InputError(f"YAML syntax: {problem}{context}", SourceLocation(path, line, column),
                         source_line=_line(lines, line)) from None
    except yaml.reader.ReaderError as error:
        line, column = _position(text, error.position)
        raise InputError(f"YAML cannot contain the character U+{error.character:04X}"
                         if isinstance(error.character, int) else f"YAML syntax: {error.reason}",
                         SourceLocation(path, line, column), source_line=_line(lines, line)) from None
    except yaml.YAMLError as error:  # pragma: no cover - every YAML error above is located
        raise InputError(f"YAML syntax: {error}", SourceLocation(path, 1, 1), source_line=_line(lines, 1)) from None
    except RecursionError:
        raise InputError(f"the YAML is nested too deeply (more than {MAX_NESTING} levels)", SourceLocation(path, 1, 1),
                         source_line=_line(lines, 1)) from None
    finally:
        if loader is not None:
            loader.dispose()


def _check_depth(node: Node | None, path: str, lines: Sequence[str]) -> None:
    """A located InputError where collections nest deeper than
    :data:`~circa_verify.language.limits.MAX_NESTING` (a plan nests 4 deep)."""
    stack = [(node, 1)] if node is not None else []
    seen: set[int] = set()
    while stack:
        item, depth = stack.pop()
        if isinstance(item, ScalarNode) or id(item) in seen:
            continue
        seen.add(id(item))   # an alias shares its node: walk it once
        if depth > MAX_NESTING:
            mark = item.start_mark
            raise InputError(f"the YAML is nested too deeply (more than {MAX_NESTING} levels)",
                             SourceLocation(path, mark.line + 1, mark.column + 1),
                             source_line=_line(lines, mark.line + 1),
                             hint="a plan nests four levels deep (controller, rule, when, value list)")
        children = [part for pair in item.value for part in pair] if isinstance(item, MappingNode) else item.value
        stack.extend((child, depth + 1) for child in children)


def _position(text: str, offset: int) -> tuple[int, int]:
    """1-based line and column of ``offset``, counting the line breaks PyYAML counts."""
    offset = max(0, min(offset, len(text)))
    line, start = 1, 0
    for match in _YAML_LINES.finditer(text, 0, offset):
        line, start = line + 1, match.end()
    return line, offset - start + 1


def _line(lines: Sequence[str], number: int) -> str | None:
    return shown_line(lines[number - 1]) if 0 < number <= len(lines) else None


# ---------------------------------------------------------------------------
# nodes -> Plan


class _PlanReader:
    """Reads the composed YAML of one plan file into a :class:`Plan`."""

    def __init__(self, path: str, lines: Sequence[str]) -> None:
        self.path = path
        self.lines = lines
        self.spans: list[tuple[str, SourceLocation]] = []

    # -- located errors ------------------------------------------------------
    def location(self, node: Node | None) -> SourceLocation | None:
        if node is None or node.start_mark is None:
            return None
        return SourceLocation(self.path, node.start_mark.line + 1, node.start_mark.column + 1)

    def error(self, node: Node | None, message: str, hint: str | None = None) -> InputError:
        where = self.location(node)
        width = 1
        source = None
        if where is not None:
            source = _line(self.lines, where.line) or ""
            end = node.end_mark
            if isinstance(node, ScalarNode) and end is not None and end.line == node.start_mark.line:
                width = max(1, end.column - node.start_mark.column)
        return InputError(message, where, hint=hint, source_line=source, width=width)

    def record(self, key: str, node: Node) -> None:
        where = self.location(node)
        if where is not None:
            self.spans.append((key, where))

    # -- node shapes -----------------------------------------------------------
    def check_tag(self, node: Node) -> None:
        if node.tag not in _STANDARD_TAGS and not isinstance(node, _ExactScalar):
            raise self.error(node, f"unsupported YAML tag {node.tag}", "plans use plain YAML: no tags")

    def mapping(self, node: Node, what: str, allowed: Sequence[str] | None) -> list[tuple[str, ScalarNode, Node]]:
        """The (canonical key, key node, value node) entries of a mapping,
        rejecting duplicates and (if ``allowed``) unknown keys."""
        self.check_tag(node)
        if not isinstance(node, MappingNode):
            raise self.error(node, f"{what} must be a mapping (key: value lines)", _shape_hint(node))
        entries: list[tuple[str, ScalarNode, Node]] = []
        seen: dict[str, Node] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, ScalarNode) or key_node.tag == "tag:yaml.org,2002:merge":
                raise self.error(key_node, f"a key of {what} must be a plain name")
            key = canon_name(key_node.value)
            if allowed is not None and key not in allowed:
                hint = did_you_mean(key, allowed, f"keys of {what}")
                raise self.error(key_node, f"unknown key {key_node.value!r} in {what}"
                                 + (f" ({hint})" if hint.startswith("did") else ""),
                                 None if hint.startswith("did") else hint)
            if key in seen:
                first = self.location(seen[key])
                raise self.error(key_node, f"{key} is given twice in {what}",
                                 f"the first is at line {first.line}" if first else None)
            seen[key] = key_node
            self.check_tag(value_node)
            entries.append((key, key_node, value_node))
        return entries

    def sequence(self, node: Node, what: str) -> list[Node]:
        if not isinstance(node, SequenceNode):
            raise self.error(node, f"{what} must be a list", _shape_hint(node))
        for item in node.value:
            self.check_tag(item)
        return list(node.value)

    def scalar(self, node: Node, what: str) -> str:
        if not isinstance(node, ScalarNode):
            raise self.error(node, f"{what} must be a single value, not a {_shape(node)}")
        text = node.value.strip()
        if not text or (node.tag == "tag:yaml.org,2002:null" and node.style is None):
            raise self.error(node, f"{what} is missing")
        return text

    def time(self, node: Node, what: str) -> Fraction:
        exact = getattr(node, "exact", None)
        if isinstance(exact, (int, Fraction)) and not isinstance(exact, bool):
            value = Fraction(exact)
        else:
            text = self.scalar(node, what)
            parts = split_time_text(text, brackets=True)
            if parts is None:
                raise self.error(node, f"malformed time {text!r} for {what}",
                                 "a time is a number of seconds (30, 0.1) or a string like 500ms, 12.5s, 250us")
            number, unit = parts
            factor = Fraction(1)
            if unit:
                try:
                    factor = unit_factor(unit)
                except KeyError:
                    hint = did_you_mean(unit.lower(), UNITS, "units")
                    raise self.error(node, f"unknown time unit {unit!r} in {text!r}"
                                     + (f" ({hint})" if hint.startswith("did") else ""),
                                     "units: s, ms, us (or seconds, milliseconds, microseconds)") from None
            try:
                value = parse_decimal(number) * factor
            except ValueError as problem:
                raise self.error(node, f"time {text!r} for {what}: {problem}",
                                 "a time is a number of seconds (30, 0.1) or a string like 500ms, 12.5s, 250us") from None
        if value < 0:
            raise self.error(node, f"{what} cannot be negative: {format_time(value)}")
        return value

    # -- the plan --------------------------------------------------------------
    def read(self, node: Node | None, given_domain: Domain | None) -> Plan:
        if node is None:
            raise InputError("the plan file is empty", SourceLocation(self.path, 1, 1),
                             source_line=_line(self.lines, 1) or "",
                             hint="a plan needs at least 'domain: FILE.circa'")
        # an optional key with an empty (null) value is as good as absent
        entries = {key: (key_node, value) for key, key_node, value in self.mapping(node, "the plan", PLAN_KEYS)
                   if key == "domain" or not _is_null(value)}

        if "domain" in entries:
            self.record("domain", entries["domain"][1])
        if given_domain is not None:
            domain = given_domain
        elif "domain" in entries:
            domain = self.domain(entries["domain"][1])
        else:
            raise self.error(node, "the plan names no domain", "add 'domain: FILE.circa' (relative to this plan)")

        rules: tuple[Rule, ...] | None = None
        if "controller" in entries:
            key_node, value = entries["controller"]
            self.record("controller", key_node)
            if not _is_null(value):
                rules = self.controller(value, domain)

        schedule_node = entries.get("schedule", (None, None))[1]
        test_time = Fraction(0)
        loop: tuple[int, ...] = ()
        schedule_span = None
        if schedule_node is not None and not _is_null(schedule_node):
            self.record("schedule", entries["schedule"][0])
            schedule_span = self.location(entries["schedule"][0])
            parts = {k: v for k, _, v in self.mapping(schedule_node, "schedule", _SCHEDULE_KEYS)}
            if "test-time" in parts:
                self.record("schedule.test-time", parts["test-time"])
                test_time = self.time(parts["test-time"], "test-time")
            if "loop" in parts:
                self.record("schedule.loop", parts["loop"])
                loop = self.loop(parts["loop"], rules)
        schedule = Schedule(test_time, loop, span=schedule_span)

        response: list[tuple[str, Fraction]] = []
        response_nodes: dict[str, Node] = {}
        if "response" in entries and not _is_null(entries["response"][1]):
            for key, key_node, value in self.mapping(entries["response"][1], "response", None):
                self.action(key_node, key, domain, "a response bound")
                self.record(f"response:{key}", value)
                bound = self.time(value, f"the response bound of {key}")
                if bound <= 0:
                    raise self.error(value, f"the response bound of {key} must be greater than 0")
                response.append((key, bound))
                response_nodes[key] = value

        if rules is not None:
            used = {rule.action for rule in rules}
            for action, node in response_nodes.items():
                if action not in used:
                    raise self.error(node, f"no rule does {action}, so its response bound would bound nothing",
                                     "the actions of the rules: " + ", ".join(sorted(used)))
            self.check_timing(domain, rules, schedule, dict(response), response_nodes, entries)

        engine = None
        if "engine" in entries:
            value = entries["engine"][1]
            self.record("engine", value)
            engine = canon_name(self.scalar(value, "engine"))
            if engine not in ENGINES:
                hint = did_you_mean(engine, ENGINES, "engines")
                raise self.error(value, f"unknown engine {engine}" + (f" ({hint})" if hint.startswith("did") else ""),
                                 "the engines: " + ", ".join(ENGINES))

        certificate = None
        if "certificate" in entries:
            value = entries["certificate"][1]
            self.record("certificate", value)
            certificate = self.scalar(value, "certificate")

        return Plan(
            path=self.path,
            domain=domain,
            rules=rules,
            schedule=schedule,
            response=tuple(response),
            engine=engine,
            certificate=certificate,
            spans=tuple(self.spans),
        )

    def domain(self, node: Node) -> Domain:
        written = self.scalar(node, "domain")
        resolved = os.path.join(os.path.dirname(self.path), written)
        if os.path.isdir(resolved):
            raise self.error(node, f"the domain {written} is a folder, not a domain file",
                             "name the .circa file, relative to the plan file")
        if not os.path.isfile(resolved):
            circas = sorted(f for f in os.listdir(os.path.dirname(resolved) or ".") if f.endswith(".circa")) \
                if os.path.isdir(os.path.dirname(resolved) or ".") else []
            close = did_you_mean(os.path.basename(written), circas, "domain files beside it")
            raise self.error(node, f"no such domain file: {written}",
                             f"looked for {resolved}; the domain is relative to the plan file"
                             + (f"; {close}" if circas else ""))
        return load_domain(resolved)

    def action(self, node: Node, name: str, domain: Domain, role: str) -> None:
        actions = [t.name for t in domain.actions]
        if name not in actions:
            try:
                other = domain.transition(name)
            except KeyError:
                hint = did_you_mean(name, actions, "actions")
                raise self.error(node, f"no action {name} in the domain"
                                 + (f" ({hint})" if hint.startswith("did") else ""),
                                 None if hint.startswith("did") else hint) from None
            raise self.error(node, f"{name} is {_article(other.kind)}, not an ACTION: {role} names an action",
                             "the controller can only do actions; " + did_you_mean(name, actions, "actions"))

    # -- controller --------------------------------------------------------------
    def controller(self, node: Node, domain: Domain) -> tuple[Rule, ...]:
        rules = []
        for index, item in enumerate(self.sequence(node, "controller")):
            parts = {k: (kn, v) for k, kn, v in self.mapping(item, f"rule {index}", _RULE_KEYS)}
            self.record(f"rule:{index}", item)
            if "when" not in parts:
                raise self.error(item, f"rule {index} has no 'when'", "add when: {feature: value, ...}")
            if "do" not in parts:
                raise self.error(item, f"rule {index} has no 'do'", "add do: ACTION-NAME")
            when = parts["when"][1]
            self.record(f"rule:{index}:when", when)
            test = self.test(when, domain, index)
            do = parts["do"][1]
            self.record(f"rule:{index}:do", do)
            action = canon_name(self.scalar(do, "do"))
            self.action(do, action, domain, "'do'")
            rules.append(Rule(index, test, action, span=self.location(item)))
        return tuple(rules)

    def test(self, node: Node, domain: Domain, index: int) -> tuple[tuple[Literal, ...], ...]:
        if isinstance(node, SequenceNode):
            cubes = self.sequence(node, f"the 'when' of rule {index}")
            if not cubes:
                raise self.error(node, f"the 'when' of rule {index} is an empty list: it would never hold",
                                 "write {} for a test that always holds")
            return tuple(self.cube(cube, domain, index) for cube in cubes)
        return (self.cube(node, domain, index),)

    def cube(self, node: Node, domain: Domain, index: int) -> tuple[Literal, ...]:
        literals = []
        for fname, key_node, value in self.mapping(node, f"the 'when' of rule {index}", None):
            feature_names = domain.feature_names
            if fname not in feature_names:
                hint = did_you_mean(fname, feature_names, "features")
                raise self.error(key_node, f"no feature {fname}" + (f" ({hint})" if hint.startswith("did") else ""),
                                 None if hint.startswith("did") else hint)
            feature = domain.feature(fname)
            negated = False
            spec = value
            if isinstance(value, MappingNode):
                inner = self.mapping(value, f"the test of {fname}", ("not",))
                if len(inner) != 1:
                    raise self.error(value, f"the test of {fname} must be {{not: value}} or {{not: [values]}}")
                negated = True
                spec = inner[0][2]
            if isinstance(spec, SequenceNode):
                value_nodes = self.sequence(spec, f"the values of {fname}")
                if not value_nodes:
                    raise self.error(spec, f"an empty list of values for {fname}")
            else:
                value_nodes = [spec]
            written: list[str] = []
            for value_node in value_nodes:
                v = canon_value(self.scalar(value_node, f"the value of {fname}"))
                if v not in feature.values:
                    hint = did_you_mean(v, feature.values, f"values of {fname}")
                    raise self.error(value_node, f"{fname} has no value {v}"
                                     + (f" ({hint})" if hint.startswith("did") else ""),
                                     None if hint.startswith("did") else hint)
                if v in written:
                    raise self.error(value_node, f"value {v} is listed twice for {fname}")
                written.append(v)
            chosen = frozenset(written)
            allowed = frozenset(feature.values) - chosen if negated else chosen
            lit = Literal(fname, allowed, negated, tuple(written), span=self.location(key_node))
            if not allowed:
                raise self.error(key_node, f"{lit} excludes every value of {fname}: rule {index} would never apply")
            literals.append(lit)
        return tuple(literals)

    # -- schedule ------------------------------------------------------------------
    def loop(self, node: Node, rules: tuple[Rule, ...] | None) -> tuple[int, ...]:
        items = self.sequence(node, "schedule.loop")
        if rules is None:
            raise self.error(node, "schedule.loop names rules, but the plan has no controller",
                             "add a controller, or drop the loop and let synthesis schedule the TAPs")
        if not items:
            raise self.error(node, "schedule.loop is empty", "list rule indices, e.g. [0, 1, 0]")
        loop = []
        for item in items:
            text = self.scalar(item, "a loop entry")
            if not _INDEX.fullmatch(text):
                raise self.error(item, f"a loop entry is a rule index (0, 1, ...), not {text!r}")
            digits = len(text.strip().lstrip("+-"))
            if digits > MAX_INTEGER_DIGITS:
                raise self.error(item, f"a loop entry of {digits} digits is out of range "
                                       f"(at most {MAX_INTEGER_DIGITS} digits)",
                                 f"the controller has {len(rules)} rule(s): 0..{len(rules) - 1}"
                                 if rules else "the controller has no rules")
            index = int(text)
            if not 0 <= index < len(rules):
                raise self.error(item, f"rule index {index} is out of range",
                                 f"the controller has {len(rules)} rule(s): 0..{len(rules) - 1}"
                                 if rules else "the controller has no rules")
            loop.append(index)
        missing = [rule.index for rule in rules if rule.index not in loop]
        if missing:
            rule = rules[missing[0]]
            raise self.error(node, f"rule {rule.index} (do {rule.action}) never runs in the loop",
                             "every rule must occur at least once in schedule.loop (SEMANTICS.md section 2)")
        return tuple(loop)

    def check_timing(self, domain: Domain, rules: tuple[Rule, ...], schedule: Schedule,
                     response: dict[str, Fraction], response_nodes: dict[str, Node],
                     entries: dict[str, tuple[Node, Node]]) -> None:
        """SEMANTICS.md section 2: every r_i > 0; a stated R is not below r_i."""
        runtimes = rule_runtimes(domain, rules, schedule.test_time)
        for rule, runtime in zip(rules, runtimes):
            if runtime <= 0:
                raise self.error(entries["controller"][1].value[rule.index]
                                 if isinstance(entries["controller"][1], SequenceNode) else None,
                                 f"rule {rule.index} takes no time (test time + WORST-CASE-EXEC-TIME = 0)",
                                 "a zero-time TAP loop would let time stop: give a positive test-time")
        for timing in rule_timings(domain, rules, schedule, response):
            if timing.stated and timing.response < timing.runtime:
                rule = rules[timing.rule]
                raise self.error(
                    response_nodes.get(rule.action),
                    f"the response bound {format_time(timing.response)} of {rule.action} is below the runtime "
                    f"of rule {rule.index}: r_{rule.index} = test time {format_time(schedule.test_time)} + "
                    f"WORST-CASE-EXEC-TIME {format_time(domain.transition(rule.action).wcet)} "
                    f"= {format_time(timing.runtime)}",
                    "a rule cannot respond faster than it runs (SEMANTICS.md section 2)")


def _is_null(node: Node) -> bool:
    if isinstance(node, _ExactScalar):
        return node.exact is None
    return isinstance(node, ScalarNode) and node.tag == "tag:yaml.org,2002:null"


def _shape(node: Node) -> str:
    if isinstance(node, MappingNode):
        return "mapping"
    if isinstance(node, SequenceNode):
        return "list"
    return "single value"


def _shape_hint(node: Node) -> str:
    return f"found a {_shape(node)}"


def _article(kind: Kind) -> str:
    return {"event": "an EVENT", "temporal": "a TEMPORAL", "reliable-temporal": "a RELIABLE-TEMPORAL",
            "action": "an ACTION"}[kind.value]
