"""Mutated domain and plan files load cleanly or fail with a located error:
``path:line:col: error: ...``, never any other exception (issue 2, "Done when")."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from circa_verify.language.errors import InputError, shown_line
from circa_verify.language.grammar import load_domain, parse_domain
from circa_verify.language.lint import lint_file, render_lint
from circa_verify.language.plan import load_plan

DATA = Path(__file__).parent / "cases"
DOMAINS = ("fig2.circa", "puma-interface.circa", "iru.circa", "handover.circa", "ghost-benign.circa", "bad-temporal.circa")
PLANS = (("fig2.yaml", "fig2.circa"), ("puma-interface.yaml", "puma-interface.circa"), ("iru.yaml", "iru.circa"),
         ("handover-split.yaml", "handover.circa"), ("emergency-tight.yaml", "emergency.circa"))
_TOKEN = re.compile(rb"(\s+|[()\[\]{}:,;])")
_LOCATED = re.compile(r"^(?P<path>.+):(?P<line>\d+):(?P<col>\d+): error: ", re.S)

SETTINGS = settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                              HealthCheck.too_slow])


@st.composite
def mutated(draw, original: bytes) -> bytes:
    """One to three mutations: delete, swap, duplicate or replace a token,
    truncate, or insert random bytes."""
    data = original
    for _ in range(draw(st.integers(1, 3))):
        tokens = [t for t in _TOKEN.split(data) if t]
        kind = draw(st.sampled_from(["delete", "swap", "duplicate", "replace", "truncate", "insert", "flip"]))
        if not tokens:
            kind = "insert"
        if kind == "delete":
            i = draw(st.integers(0, len(tokens) - 1))
            del tokens[i]
        elif kind == "swap":
            i, j = draw(st.integers(0, len(tokens) - 1)), draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
        elif kind == "duplicate":
            i = draw(st.integers(0, len(tokens) - 1))
            tokens.insert(i, tokens[i])
        elif kind == "replace":
            i, j = draw(st.integers(0, len(tokens) - 1)), draw(st.integers(0, len(tokens) - 1))
            tokens[i] = tokens[j]
        if kind in ("delete", "swap", "duplicate", "replace"):
            data = b"".join(tokens)
        elif kind == "truncate":
            data = data[: draw(st.integers(0, len(data)))]
        elif kind == "insert":
            at = draw(st.integers(0, len(data)))
            data = data[:at] + draw(st.binary(min_size=1, max_size=4)) + data[at:]
        else:  # flip one byte
            if data:
                at = draw(st.integers(0, len(data) - 1))
                data = data[:at] + bytes([draw(st.integers(0, 255))]) + data[at + 1:]
    return data


_YAML_BREAKS = re.compile("\r\n|[\n\r\x85\u2028\u2029]")


def assert_located(error: InputError, *paths: str, data: bytes | None = None, yaml: bool = False) -> None:
    """The error names one of ``paths`` with line and column; for the
    mutated file itself (``data``), the quoted line is that line of the file
    and the caret lies on it."""
    text = str(error)
    match = _LOCATED.match(text)
    assert match, text
    assert match.group("path") in paths, text
    line, column = int(match.group("line")), int(match.group("col"))
    assert line >= 1 and column >= 1, text
    if data is None or match.group("path") != paths[0]:
        return
    try:
        decoded = data.decode("utf-8")
    except UnicodeDecodeError:
        return
    if decoded.startswith("\ufeff"):
        decoded = " " + decoded[1:]
    lines = _YAML_BREAKS.split(decoded) if yaml else decoded.split("\n")
    assert line <= max(1, len(lines)), text
    if line <= len(lines):
        shown = shown_line(lines[line - 1]).expandtabs(1)
        assert text.split("\n")[1] == "  " + shown, text
        assert column <= len(shown) + 1, text


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    target = tmp_path_factory.mktemp("mutants")
    for name in set(DOMAINS) | {d for _, d in PLANS}:
        shutil.copy(DATA / name, target / name)
    return target


def check_mutants(path: Path, original: bytes, load, transitions_of, also_named=lambda: (), *, yaml=False) -> None:
    """Write mutants of ``original`` to ``path``: each either fails to
    ``load`` with an error located in ``path`` (or in one of the files
    ``also_named()`` lists), or loads, has transitions and is summarized."""

    @SETTINGS
    @given(mutated(original))
    def check(data):
        path.write_bytes(data)
        try:
            loaded = load(str(path))
        except InputError as error:
            assert_located(error, str(path), *also_named(), data=data, yaml=yaml)
        else:
            assert transitions_of(loaded)
            render_lint(lint_file(str(path)))  # a clean load also summarizes

    check()


@pytest.mark.parametrize("name", DOMAINS)
def test_mutated_domains_fail_only_with_located_errors(folder, name):
    check_mutants(folder / f"mutant-{name}", (DATA / name).read_bytes(), load_domain,
                  lambda domain: domain.transitions)


@pytest.mark.parametrize("plan, domain", PLANS)
def test_mutated_plans_fail_only_with_located_errors(folder, plan, domain):
    # the plan names its domain relative to itself, and a mutated `domain:`
    # may name another file of the folder
    check_mutants(folder / plan, (DATA / plan).read_bytes(), load_plan, lambda loaded: loaded.domain.transitions,
                  lambda: [str(p) for p in folder.iterdir()], yaml=True)


_SOUP = list("()[]:;-_ \n\tabTnil0123.5") + [
    " EVENT ", " ACTION ", " TEMPORAL ", " RELIABLE-TEMPORAL ", " PRECONDS: ", " POSTCONDS: ", " MIN-DELAY: ",
    " MAX-DELAY: ", " WORST-CASE-EXEC-TIME: ", "(NOT ", "(ONE-OF ", " FEATURES ", " INITIAL ", " GOALS ",
    "(failure T)", "[ms]", " DOMAIN ", "x:", "((x T))",
]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(_SOUP), max_size=40).map("".join))
def test_random_token_soup_never_crashes(text):
    try:
        parse_domain(text, "soup.circa")
    except InputError as error:
        assert_located(error, "soup.circa")
