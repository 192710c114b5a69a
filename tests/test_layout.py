"""The package's shape as issue 11 fixed it: folders by pipeline stage, no
import cycle among its modules, no module over 800 lines, at most 18
modules and packages at the top, and no function-level import of the
package's own modules (an import inside a function hides the import graph)
except those marked ``# deferred: startup time`` in :mod:`circa_verify.api`
and the command line, :mod:`circa_verify.cli` (a package: the verify command apart):
the engines a command does not run are not loaded at its start. A deferred
import counts as an edge of the import graph all the same, so it cannot
hide a cycle."""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "circa_verify"
STAGES = ("language", "semantics", "symbolic", "latency", "zones", "synthesis", "simulator", "certify",
          "reports", "exporters", "margins", "studies")


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def _imports(name: str, path: Path) -> list[tuple[str, ast.AST, bool]]:
    """``(imported module, node, at module level)`` for each import of the package's own code."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    in_function = {id(inner) for outer in ast.walk(tree)
                   if isinstance(outer, (ast.FunctionDef, ast.AsyncFunctionDef))
                   for inner in ast.walk(outer) if inner is not outer}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] == "circa_verify":
                targets = [source]
                targets += [f"{source}.{alias.name}" for alias in node.names]
                out += [(t, node, id(node) not in in_function) for t in targets]
        elif isinstance(node, ast.Import):
            out += [(alias.name, node, id(node) not in in_function) for alias in node.names
                    if alias.name.split(".")[0] == "circa_verify"]
    return out


def test_the_folders_are_the_pipeline():
    present = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert set(STAGES) <= present, sorted(set(STAGES) - present)


def test_at_most_eighteen_modules_and_packages_at_the_top():
    # 18: issue 16 adds studies/ (sweeps and campaigns over many plans or runs on Dask), a stage of its own
    top = [p.name for p in PACKAGE.iterdir()
           if (p.suffix == ".py") or (p.is_dir() and (p / "__init__.py").exists())]
    assert len(top) <= 18, sorted(top)


@pytest.mark.parametrize("name", sorted(_modules()))
def test_no_module_is_over_800_lines(name):
    lines = _modules()[name].read_text(encoding="utf-8").count("\n")
    assert lines <= 800, f"{name} has {lines} lines"


def test_no_import_cycle_among_modules():
    modules = _modules()
    graph = nx.DiGraph()
    graph.add_nodes_from(modules)
    for name, path in modules.items():
        for target, _node, _top in _imports(name, path):
            if target in modules and target != name:
                graph.add_edge(name, target)
    cycles = list(nx.simple_cycles(graph))
    assert not cycles, cycles[:5]


def test_no_function_level_import_of_the_package():
    modules = _modules()
    hidden = set()
    for name, path in modules.items():
        lines = path.read_text(encoding="utf-8").splitlines()
        for _target, node, top in _imports(name, path):
            deferred = ((name == "circa_verify.api" or name == "circa_verify.cli" or name.startswith("circa_verify.cli."))
                        and lines[node.lineno - 1].endswith("# deferred: startup time"))
            if not top and not deferred:
                hidden.add(f"{name}:{node.lineno}")
    assert not hidden, sorted(hidden)
