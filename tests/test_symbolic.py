"""Conformance of every BDD backend with the StateSpace Protocol (issue 3).

One suite (:class:`TestSpaceConformance`), run per backend by a class
parameter (dd's ``tests/common.py`` subclasses instead). Property tests
compare each operation with a plain ``frozenset`` of explicit states on
random small domains; explicit states are tuples of values in declaration
order, enumerated by
:class:`circa_verify.semantics.world.World`.
"""

from __future__ import annotations

import gc
import itertools
from fractions import Fraction

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circa_verify.language.model import Domain, Feature, Kind, Literal, Outcome, Transition
from circa_verify.symbolic import (
    BACKENDS,
    StateSpace,
    available_backends,
    default_backend,
    make_space,
    variable_order,
)
from circa_verify.symbolic.reach import reachable, reachable_layers
from circa_verify.semantics.world import World

# The same property methods run under one subclass per backend on purpose
# (dd's tests/common.py); hypothesis would flag that as differing executors.
PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.differing_executors])


# -- a small, obviously correct reference ------------------------------------


def domain_of(features, transitions=(), initial=()):
    return Domain(
        name="random",
        path="<test>",
        features=tuple(Feature(n, tuple(v)) for n, v in features),
        initial=tuple(initial),
        goals=(),
        transitions=tuple(transitions),
    )


class Explicit:
    """Every state of a list of features, as value tuples in World order."""

    def __init__(self, features):
        self.features = [(n, tuple(v)) for n, v in features]
        self.names = [n for n, _ in self.features]
        world = World(domain_of(self.features))
        self.universe = [tuple(world.decode(s)[n] for n in self.names) for s in world.all_states()]
        self.all = frozenset(self.universe)

    def as_dict(self, state):
        return dict(zip(self.names, state))

    def where(self, predicate):
        return frozenset(s for s in self.universe if predicate(self.as_dict(s)))

    def update(self, state, assignments):
        d = self.as_dict(state)
        d.update(assignments)
        return tuple(d[n] for n in self.names)

    def index_key(self, state):
        return tuple(values.index(v) for (_, values), v in zip(self.features, state))


def states_of(space, ref, handle):
    """The explicit states of a handle, checking that it holds valid states
    only (no invalid code of the encoding: those would count but not list)."""
    listed = frozenset(tuple(s[n] for n in ref.names) for s in space.iter_states(handle))
    assert space.subset(handle, space.full)
    assert space.count(handle) == len(listed)
    return listed


# -- hypothesis strategies ------------------------------------------------------


@st.composite
def feature_lists(draw):
    count = draw(st.integers(2, 4))
    return [(f"f{i}", tuple(f"v{j}" for j in range(draw(st.integers(1, 4))))) for i in range(count)]


@st.composite
def cubes_over(draw, features):
    """A cube: some features, each with a (possibly empty) set of values."""
    chosen = draw(st.lists(st.sampled_from(features), unique_by=lambda f: f[0], max_size=len(features)))
    return {name: frozenset(draw(st.lists(st.sampled_from(values), unique=True))) for name, values in chosen}


@st.composite
def set_exprs(draw, features):
    """A set as a union of cubes (the empty union included)."""
    return draw(st.lists(cubes_over(features), max_size=3))


@st.composite
def literals_over(draw, features):
    name, values = draw(st.sampled_from(features))
    allowed = frozenset(draw(st.lists(st.sampled_from(values), unique=True)))
    return Literal(name, allowed)


@st.composite
def outcomes_over(draw, features):
    chosen = draw(st.lists(st.sampled_from(features), unique_by=lambda f: f[0], max_size=len(features)))
    return {name: draw(st.sampled_from(values)) for name, values in chosen}


@st.composite
def scenarios(draw):
    """A feature list with two random sets, two literals and an outcome."""
    features = draw(feature_lists())
    return (
        features,
        draw(set_exprs(features)),
        draw(set_exprs(features)),
        draw(st.lists(literals_over(features), max_size=3)),
        draw(outcomes_over(features)),
    )


def cube_holds(cube, state):
    return all(state[n] in allowed for n, allowed in cube.items())


def build(space, ref, expr):
    handle = space.union_all(space.cube(c) for c in expr)
    expected = ref.where(lambda s: any(cube_holds(c, s) for c in expr))
    return handle, expected


# -- the conformance suite --------------------------------------------------------


def _backend_available(name):
    return pytest.mark.skipif(name not in available_backends(), reason=f"{name} is not installed")


#: the (backend, encoding) pairs the suite runs against, each skipped
#: where its package is not installed
SPACE_KINDS = [
    pytest.param((backend, encoding), id=name, marks=_backend_available(backend))
    for name, backend, encoding in [("cudd", "cudd", "binary"), ("autoref", "autoref", "binary"),
                                    ("pyeda", "pyeda", "binary"), ("cudd-onehot", "cudd", "onehot")]
]


class TestSpaceConformance:
    """Every test here runs against every backend and encoding of
    :data:`SPACE_KINDS` (a class-scoped parameter, so that the property
    tests see one backend for all their examples)."""

    backend: str = ""
    encoding: str = "binary"

    @pytest.fixture(scope="class", autouse=True, params=SPACE_KINDS)
    @classmethod
    def space_kind(cls, request):
        cls.backend, cls.encoding = request.param

    def make(self, features, extra=(), order=None):
        return make_space(features, self.backend, extra, encoding=self.encoding, order=order)

    # constants and the Protocol itself

    def test_is_a_state_space(self):
        space = self.make([("a", ("x", "y", "z")), ("b", ("T", "nil"))])
        assert isinstance(space, StateSpace)
        assert space.backend == self.backend
        assert dict(space.features) == {"a": ("x", "y", "z"), "b": ("T", "nil")}

    def test_full_excludes_invalid_codes(self):
        space = self.make([("a", ("x", "y", "z")), ("b", ("1", "2", "3", "4", "5")), ("c", ("only",))])
        assert space.count(space.full) == 15
        assert space.count(space.empty) == 0
        assert space.is_empty(space.complement(space.full))
        assert space.is_full(space.complement(space.empty))
        assert len(list(space.iter_states(space.full))) == 15

    def test_iter_states_in_world_order(self):
        features = [("a", ("x", "y", "z")), ("b", ("T", "nil"))]
        space = self.make(features)
        world = World(domain_of(features))
        assert list(space.iter_states(space.full)) == [world.decode(s) for s in world.all_states()]

    def test_exact_count_beyond_double_precision(self):
        space = self.make([(f"f{i}", ("a", "b", "c")) for i in range(40)])
        assert space.count(space.full) == 3**40
        one = space.assignment({"f0": "a"})
        assert space.count(one) == 3**39
        assert space.count(space.cube({"f0": {"b", "c"}})) == 2 * 3**39
        assert space.count(space.image(one, {"f1": "b"})) == 3**38

    def test_cubes_of_constants(self):
        space = self.make([("a", ("x", "y", "z")), ("b", ("T", "nil"))])
        assert space.cubes(space.full) == [{}]
        assert space.cubes(space.empty) == []
        assert space.pick(space.empty) is None
        assert list(space.iter_states(space.empty)) == []
        assert space.split(space.empty, "a") == {}

    def test_cubes_merge_values_with_equal_cofactors(self):
        space = self.make([("a", ("x", "y", "z")), ("b", ("T", "nil"))])
        s = space.union(space.assignment({"a": "x"}), space.assignment({"a": "y", "b": "T"}))
        assert space.count(s) == 3
        got = space.cubes(s)
        assert sorted(got, key=repr) == sorted(
            [{"a": frozenset({"x"})}, {"a": frozenset({"y"}), "b": frozenset({"T"})}], key=repr
        )
        space2 = self.make([("a", ("x", "y", "z")), ("b", ("T", "nil"))])
        s2 = space2.cube({"a": {"x", "z"}})
        assert space2.cubes(s2) == [{"a": frozenset({"x", "z"})}]

    def test_equal_handles_compare_and_hash_alike(self):
        space = self.make([("a", ("x", "y", "z")), ("b", ("T", "nil"))])
        one = space.union(space.assignment({"a": "x"}), space.assignment({"a": "y"}))
        other = space.complement(space.literal(Literal("a", frozenset({"z"}))))
        assert space.equal(one, other)
        assert one == other and hash(one) == hash(other)
        assert {one: 1}[other] == 1

    def test_bad_names_raise(self):
        space = self.make([("a", ("x", "y")), ("b", ("T", "nil"))])
        with pytest.raises(ValueError, match="unknown feature 'c'"):
            space.literal(Literal("c", frozenset({"x"})))
        with pytest.raises(ValueError, match="no value 'w'"):
            space.assignment({"a": "w"})
        with pytest.raises(ValueError, match="no value 'w'"):
            space.image(space.full, {"a": "w"})
        with pytest.raises(ValueError, match="missing"):
            space.state({"a": "x"})
        with pytest.raises(ValueError, match="unknown feature"):
            space.split(space.full, "nope")
        with pytest.raises(ValueError, match="declared twice"):
            self.make([("a", ("x",)), ("a", ("y",))])
        with pytest.raises(ValueError, match="no values"):
            self.make([("a", ())])

    def test_domain_order_and_extra_features(self):
        def event(name, *features):
            return Transition(name, Kind.EVENT, (), (Outcome(tuple((f, "T") for f in features)),))

        bools = ("T", "nil")
        domain = domain_of(
            [("a", bools), ("b", bools), ("c", bools), ("d", bools)],
            [event("ac", "a", "c"), event("bd", "b", "d"), event("ac2", "a", "c")],
        )
        space = self.make(domain, extra=[("@ghost", ("none", "0", "1"))])
        assert space.order == ("@ghost", "a", "c", "b", "d")
        assert tuple(space.features) == ("a", "b", "c", "d", "@ghost")
        assert space.count(space.full) == 48
        ghost = space.assignment({"@ghost": "0"})
        assert space.count(ghost) == 16
        assert space.pick(ghost) == {"a": "T", "b": "T", "c": "T", "d": "T", "@ghost": "0"}

    def test_explicit_order_is_used(self):
        space = self.make([("a", ("x", "y")), ("b", ("T", "nil"))], order=("b", "a"))
        assert space.order == ("b", "a")
        with pytest.raises(ValueError, match="once"):
            self.make([("a", ("x", "y")), ("b", ("T", "nil"))], order=("a",))

    def test_collected_inside_a_reference_cycle(self):
        # a space (with live sets) caught in a garbage cycle must not make
        # its BDD package complain (unraisable errors fail this suite)
        for _ in range(3):
            space = self.make([("a", ("x", "y", "z")), ("b", ("T", "nil"))])
            handle = space.image(space.full, {"a": "y"})
            holder = {"space": space, "handle": handle}
            holder["self"] = holder
            del space, handle, holder
        gc.collect()

    def test_reachability_matches_explicit_search(self):
        def L(f, v):
            return Literal(f, frozenset({v}))

        n = 3
        features = [(f"alarm{i}", ("off", "on", "handled")) for i in range(n)] + [(f"light{i}", ("nil", "T")) for i in range(n)]
        transitions = []
        for i in range(n):
            transitions.append(
                Transition(f"raise{i}", Kind.EVENT, (L(f"alarm{i}", "off"),), (Outcome(((f"alarm{i}", "on"), (f"light{i}", "T"))),))
            )
            transitions.append(
                Transition(
                    f"handle{i}",
                    Kind.ACTION,
                    (L(f"alarm{i}", "on"),),
                    (Outcome(((f"alarm{i}", "handled"), (f"light{i}", "nil"))), Outcome(failure=True)),
                    wcet=Fraction(1),
                )
            )
        initial = [L(f"alarm{i}", "off") for i in range(n)] + [L(f"light{i}", "nil") for i in range(n)]
        domain = domain_of(features, transitions, initial)
        space = self.make(domain)
        init = space.conjunction(domain.initial)
        layers = reachable_layers(space, init, domain.transitions)
        closure = reachable(space, init, domain.transitions)
        assert space.equal(space.union_all(layers), closure)
        world = World(domain)
        seen = set(world.initial_states())
        todo = list(seen)
        while todo:
            s = todo.pop()
            for t in domain.transitions:
                if world.enabled(t, s):
                    for succ in world.outcomes(t, s):
                        if succ is not None and succ not in seen:
                            seen.add(succ)
                            todo.append(succ)
        assert space.count(closure) == len(seen) == 27
        assert {tuple(sorted(world.decode(s).items())) for s in seen} == {
            tuple(sorted(s.items())) for s in space.iter_states(closure)
        }
        assert len(layers) == 2 * n + 1
        assert [space.count(layer) for layer in layers] == [1, 3, 6, 7, 6, 3, 1]

    # properties against the explicit reference

    def both_sets(self, scenario):
        """The space and explicit reference of a scenario's features, and its
        two sets built in both: ``space, ref, (a, ra), (b, rb)``."""
        features, ea, eb, _, _ = scenario
        space, ref = self.make(features), Explicit(features)
        return space, ref, build(space, ref, ea), build(space, ref, eb)

    @PROPERTY
    @given(scenarios())
    def test_boolean_operations(self, scenario):
        space, ref, (a, ra), (b, rb) = self.both_sets(scenario)
        assert states_of(space, ref, a) == ra
        assert states_of(space, ref, space.full) == ref.all
        assert states_of(space, ref, space.union(a, b)) == ra | rb
        assert states_of(space, ref, space.intersect(a, b)) == ra & rb
        assert states_of(space, ref, space.difference(a, b)) == ra - rb
        assert states_of(space, ref, space.complement(a)) == ref.all - ra
        assert space.equal(a, b) == (ra == rb)
        assert space.subset(a, b) == (ra <= rb)
        assert space.is_empty(a) == (not ra)
        assert space.is_full(a) == (ra == ref.all)
        assert space.disjoint(a, b) == (not ra & rb)
        assert space.count(a) == len(ra)
        assert space.count(space.complement(a)) == len(ref.all) - len(ra)

    @PROPERTY
    @given(scenarios())
    def test_building_sets(self, scenario):
        features, ea, _, literals, outcome = scenario
        space, ref = self.make(features), Explicit(features)
        for lit in literals:
            assert states_of(space, ref, space.literal(lit)) == ref.where(lambda s: s[lit.feature] in lit.allowed)
        conj = ref.where(lambda s: all(s[l.feature] in l.allowed for l in literals))
        assert states_of(space, ref, space.conjunction(literals)) == conj
        assert states_of(space, ref, space.assignment(outcome)) == ref.where(
            lambda s: all(s[f] == v for f, v in outcome.items())
        )
        for c in ea:
            assert states_of(space, ref, space.cube(c)) == ref.where(lambda s: cube_holds(c, s))
        some = ref.universe[len(ref.universe) // 2]
        single = space.state(ref.as_dict(some))
        assert states_of(space, ref, single) == {some}
        a, ra = build(space, ref, ea)
        assert states_of(space, ref, space.from_states(ref.as_dict(s) for s in ra)) == ra
        for s in ref.universe:
            assert space.contains(a, ref.as_dict(s)) == (s in ra)

    @PROPERTY
    @given(scenarios())
    def test_image_and_preimage(self, scenario):
        features, _, _, literals, outcome = scenario
        space, ref, (a, ra), (b, rb) = self.both_sets(scenario)
        image = frozenset(ref.update(s, outcome) for s in ra)
        assert states_of(space, ref, space.image(a, outcome)) == image
        preimage = frozenset(s for s in ref.universe if ref.update(s, outcome) in ra)
        assert states_of(space, ref, space.preimage(a, outcome)) == preimage
        pre = ref.where(lambda s: all(s[l.feature] in l.allowed for l in literals))
        assert states_of(space, ref, space.conjunction_of(a, literals)) == ra & pre
        assert states_of(space, ref, space.post(a, literals, outcome)) == frozenset(
            ref.update(s, outcome) for s in ra & pre
        )
        second = {n: vs[-1] for n, vs in features[:1]}
        assert states_of(space, ref, space.image_many(b, [outcome, second])) == frozenset(
            ref.update(s, o) for s in rb for o in (outcome, second)
        )
        transition = Transition(
            "t", Kind.EVENT, tuple(literals), (Outcome(tuple(outcome.items())), Outcome(failure=True))
        )
        assert states_of(space, ref, space.successors(a, transition)) == frozenset(
            ref.update(s, outcome) for s in ra & pre
        )
        assert space.possibly(a, literals) == bool(ra & pre)
        assert space.necessarily(a, literals) == (ra <= pre)

    @PROPERTY
    @given(scenarios())
    def test_guarded_images_and_relations(self, scenario):
        features, _, _, literals, outcome = scenario
        space, ref, (a, ra), (b, rb) = self.both_sets(scenario)
        guard, rguard = space.conjunction(literals), ref.where(lambda s: all(s[l.feature] in l.allowed for l in literals))
        changed = [k for k, name in enumerate(ref.names) if name in outcome]

        def onto_of(sources, features_at, onto):
            """The states of ``onto`` equal to a source outside the features at ``features_at``."""
            keep = [k for k in range(len(ref.names)) if k not in features_at]
            seen = {tuple(s[k] for k in keep) for s in sources}
            return frozenset(y for y in onto if tuple(y[k] for k in keep) in seen)

        # onto inside the assignment: the image of a & guard, cut to b
        onto = space.intersect(space.assignment(outcome), b)
        ronto = frozenset(s for s in rb if all(ref.as_dict(s)[f] == v for f, v in outcome.items()))
        got = space.image_onto(a, guard, list(outcome), onto)
        assert states_of(space, ref, got) == frozenset(ref.update(s, outcome) for s in ra & rguard) & rb
        # onto anywhere: agreeing outside the features
        assert states_of(space, ref, space.image_onto(a, guard, list(outcome), b)) == onto_of(ra & rguard, changed, rb)
        # a relation of two parts, applied to two sets, cut to a third
        first = (guard, tuple(outcome), onto)
        last_name = ref.names[-1]
        second = (b, (last_name,), space.full)
        one, two = space.relation([first]), space.relation([first, second])
        expected_one = onto_of(ra & rguard, changed, ronto)
        expected_two = expected_one | onto_of(ra & rb, [len(ref.names) - 1], ref.all)
        assert states_of(space, ref, space.relation_image([(a, one)])) == expected_one
        assert states_of(space, ref, space.relation_image([(a, two)])) == expected_two
        assert states_of(space, ref, space.relation_image([(a, two)], within=b)) == expected_two & rb
        both = space.relation_image([(a, one), (b, two)], within=space.complement(a))
        expected_both = expected_one | onto_of(rb & rguard, changed, ronto) | onto_of(rb, [len(ref.names) - 1], ref.all)
        assert states_of(space, ref, both) == expected_both - ra
        assert space.is_empty(space.relation_image([(space.empty, two)]))
        assert space.is_empty(space.relation_image([(a, space.relation([]))]))

    @PROPERTY
    @given(scenarios())
    def test_reading_sets_back(self, scenario):
        features, ea, _, _, outcome = scenario
        space, ref = self.make(features), Explicit(features)
        a, ra = build(space, ref, ea)
        listed = [tuple(s[n] for n in ref.names) for s in space.iter_states(a)]
        assert listed == sorted(ra, key=ref.index_key)
        picked = space.pick(a)
        if ra:
            assert tuple(picked[n] for n in ref.names) == min(ra, key=ref.index_key)
            assert space.contains(a, picked)
        else:
            assert picked is None
        for name, values in features:
            parts = space.split(a, name)
            assert list(parts) == [v for v in values if any(ref.as_dict(s)[name] == v for s in ra)]
            for value, part in parts.items():
                assert states_of(space, ref, part) == frozenset(s for s in ra if ref.as_dict(s)[name] == value)
            assert space.values_of(a, name) == tuple(parts)
        forgotten = set(outcome)
        assert states_of(space, ref, space.forget(a, forgotten)) == frozenset(
            s for s in ref.universe if any(all(ref.as_dict(s)[n] == ref.as_dict(t)[n] for n in ref.names if n not in forgotten) for t in ra)
        )
        cubes = space.cubes(a)
        assert cubes == space.cubes(a)  # deterministic
        covered = [ref.where(lambda s, c=c: cube_holds(c, s)) for c in cubes]
        assert frozenset().union(*covered) == ra
        for x, y in itertools.combinations(covered, 2):
            assert not x & y
        for c in cubes:
            for name, allowed in c.items():
                assert allowed and allowed < frozenset(dict(features)[name])
        assert len(cubes) <= max(1, len(ra))
        assert space.node_count(a) >= 1
        assert space.node_count([a, space.full]) >= space.node_count(a)


# -- outside the per-backend suite ----------------------------------------------


def test_backends_and_choices():
    assert BACKENDS == ("cudd", "autoref", "pyeda")
    assert set(available_backends()) <= set(BACKENDS)
    assert default_backend() in available_backends()
    assert make_space([("a", ("x", "y"))]).backend == default_backend()
    with pytest.raises(ValueError, match="choose one of: auto, cudd, autoref, pyeda"):
        make_space([("a", ("x", "y"))], "buddy")
    with pytest.raises(ValueError, match="binary, onehot"):
        make_space([("a", ("x", "y"))], encoding="gray")


def test_every_backend_gives_the_same_answers():
    features = [("a", ("x", "y", "z")), ("b", ("T", "nil")), ("c", ("1", "2", "3", "4", "5"))]
    answers = []
    for backend in available_backends():
        space = make_space(features, backend)
        s = space.union(space.assignment({"a": "y", "c": "3"}), space.cube({"b": {"nil"}, "c": {"1", "5"}}))
        s = space.image(s, {"a": "z"})
        answers.append((space.count(s), space.pick(s), list(space.iter_states(s)), space.cubes(s)))
    assert all(answer == answers[0] for answer in answers)


@_backend_available("pyeda")
def test_pyeda_spaces_with_the_same_names_do_not_collide():
    features = [("a", ("x", "y", "z")), ("b", ("T", "nil"))]
    first = make_space(features, "pyeda")
    second = make_space(list(reversed(features)), "pyeda")
    assert first.prefix != second.prefix
    assert first.order == ("a", "b") and second.order == ("b", "a")
    one = first.assignment({"a": "y"})
    two = second.assignment({"a": "y"})
    # neither space's variables occur in the other's sets
    assert {v.names for v in one.support}.isdisjoint({v.names for v in two.support})
    assert first.count(one) == 2 and second.count(two) == 2
    assert first.count(first.complement(one)) == 4
    assert second.count(second.image(two, {"a": "x"})) == 2
    assert first.pick(one) == {"a": "y", "b": "T"}
    assert second.pick(two) == {"b": "T", "a": "y"}
    third = make_space(features, "pyeda")
    assert third.count(third.full) == 6 and first.count(first.full) == 6


def test_variable_order_groups_features_of_a_transition():
    def event(name, *features):
        return Transition(name, Kind.EVENT, (Literal(features[0], frozenset({"T"})),), (Outcome(tuple((f, "nil") for f in features[1:])),))

    names = [f"a{i}" for i in range(4)] + [f"l{i}" for i in range(4)]
    transitions = [event(f"t{i}", f"a{i}", f"l{i}") for i in range(4)]
    order = variable_order(names, transitions)
    assert sorted(order) == sorted(names)
    for i in range(4):
        assert abs(order.index(f"a{i}") - order.index(f"l{i}")) == 1
    assert variable_order(["x", "y"]) == ("x", "y")


def test_module_examples_run():
    import doctest

    import circa_verify.symbolic as symbolic
    import circa_verify.symbolic.encoding as encoding

    for module in (symbolic, encoding):
        failed, tried = doctest.testmod(module)
        assert tried > 0 and failed == 0, module.__name__
