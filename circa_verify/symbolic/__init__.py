"""Symbolic sets of world states on BDDs (issue 3; seed, "Notation").

``make_space(domain)`` builds a :class:`~.protocol.StateSpace` on one of the
:data:`BACKENDS`; engines use only the Protocol's methods, so they never
know which BDD package runs underneath (STYLE.md: dd's ``_abc.py``).

>>> from circa_verify.language.model import Literal
>>> space = make_space([("door", ("open", "closed", "locked")), ("light", ("T", "nil"))])
>>> shut = space.literal(Literal("door", frozenset({"closed", "locked"})))
>>> space.count(shut), space.count(space.complement(shut))
(4, 2)
>>> [{f: sorted(v) for f, v in c.items()} for c in space.cubes(space.image(shut, {"light": "T"}))]
[{'door': ['closed', 'locked'], 'light': ['T']}]
"""

from __future__ import annotations

import importlib
from typing import Sequence, Union

from ..language.model import Domain, Feature
from .encoding import ENCODINGS, Encoding, build_encoding, variable_order
from .protocol import Cube, StateSet, StateSpace

__all__ = [
    "BACKENDS",
    "ENCODINGS",
    "AUTO_PREFERENCE",
    "available_backends",
    "default_backend",
    "make_space",
    "StateSpace",
    "StateSet",
    "Cube",
    "Encoding",
    "build_encoding",
    "variable_order",
]

#: The BDD packages a state space can run on.
BACKENDS = ("cudd", "autoref", "pyeda")

#: ``auto`` takes the first installed of these: fastest first, as measured by
#: ``benchmarks/bench_symbolic.py`` (BENCHMARKS.md, "Symbolic state sets").
AUTO_PREFERENCE = ("cudd", "autoref", "pyeda")

_MODULES = {
    "cudd": ("circa_verify.symbolic.cudd_backend", "CuddSpace"),
    "autoref": ("circa_verify.symbolic.autoref_backend", "AutorefSpace"),
    "pyeda": ("circa_verify.symbolic.pyeda_backend", "PyedaSpace"),
}

FeatureSpec = Union[Feature, tuple[str, Sequence[str]]]


def _space_class(backend: str) -> type:
    module, name = _MODULES[backend]
    return getattr(importlib.import_module(module), name)


def available_backends() -> tuple[str, ...]:
    """The backends whose BDD package imports here, in :data:`BACKENDS` order."""
    found = []
    for backend in BACKENDS:
        try:
            _space_class(backend)
        except ImportError:
            continue
        found.append(backend)
    return tuple(found)


def default_backend() -> str:
    """The backend ``auto`` means here."""
    installed = available_backends()
    for backend in AUTO_PREFERENCE:
        if backend in installed:
            return backend
    raise RuntimeError("no BDD package is installed: install dd or pyeda")


def make_space(
    domain_or_features: Domain | Sequence[FeatureSpec],
    backend: str = "auto",
    extra: Sequence[tuple[str, tuple[str, ...]]] = (),
    *,
    encoding: str = "binary",
    order: Sequence[str] | None = None,
) -> StateSpace:
    """A state space over a domain's features (or ``(name, values)`` pairs).

    ``extra`` appends the engines' own features (names starting with ``@``,
    e.g. ``("@ghost", ("none", "0", "1"))``). With a :class:`Domain`, its
    transitions choose the variable order (:func:`variable_order`);
    ``order`` overrides it. ``backend`` is one of :data:`BACKENDS` or
    ``auto`` (:func:`default_backend`); ``encoding`` one of
    :data:`ENCODINGS` (binary unless measuring).
    """
    if backend == "auto":
        backend = default_backend()
    elif backend not in BACKENDS:
        raise ValueError(f"unknown BDD backend {backend!r}; choose one of: auto, {', '.join(BACKENDS)}")
    if isinstance(domain_or_features, Domain):
        features = [(f.name, tuple(f.values)) for f in domain_or_features.features]
        transitions = domain_or_features.transitions
    else:
        features = []
        for item in domain_or_features:
            if isinstance(item, Feature):
                features.append((item.name, tuple(item.values)))
            else:
                name, values = item
                features.append((name, tuple(values)))
        transitions = ()
    layout = build_encoding(features, transitions, extra=[(n, tuple(v)) for n, v in extra], kind=encoding, order=order)
    try:
        cls = _space_class(backend)
    except ImportError as error:
        raise ValueError(
            f"BDD backend {backend!r} is not installed ({error}); installed: {', '.join(available_backends())}"
        ) from error
    return cls(layout)
