"""The README is the user's documentation of the command line (issue 12,
item 6): its CI recipe installs circa-verify the way the set-up does (from
the repository: no package index serves it), and its command table names
the options and files the commands have. The README's Python example is
run as a doctest (pyproject.toml)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8")


def _section(title: str) -> str:
    start = README.index(f"## {title}\n")
    end = README.find("\n## ", start + 1)
    return README[start:end if end >= 0 else None]


def _command_rows() -> dict[str, str]:
    rows = {}
    for line in _section("Commands").splitlines():
        found = re.match(r"\| `circa-verify (\w+)", line)
        if found:
            rows[found.group(1) if found.group(1) in ("lint", "check", "synth", "taps", "export", "simulate", "margin",
                                                                            "sweep")
                 else "verify"] = line
    return rows


def test_the_ci_recipe_installs_from_the_repository():
    recipe = _section("As a merge gate")
    installs = [line.strip() for line in recipe.splitlines() if "pip install" in line and not line.strip().startswith("#")]
    assert installs, "the CI recipe installs circa-verify"
    for line in installs:
        # a registry install of the name fails: install a checkout or a git URL
        assert not re.search(r"pip install\s+['\"]?circa[-_]verify\b", line), line
        assert re.search(r"pip install\s+(\.|['\"]?git\+)", line), line


def test_the_set_up_keeps_its_two_commands():
    setup = _section("Set up")
    assert len(re.findall(r"```sh\n", setup)) == 2


@pytest.mark.parametrize("command, words", [
    ("verify", ["--no-cert", "--cert", "-o", "--dot", "--svg", "--timeline", "--html", "--min-margin", "--format"]),
    ("check", ["--plan"]),
    ("synth", ["-o", "--force", "--no-abstraction"]),
    ("taps", ["-o", "--force"]),
    ("export", ["-o", "--force", ".q", "--encoding", "symbolic", "states"]),
    ("simulate", ["--replay", "--horizon", "--html", "--workers", "--scheduler"]),
    ("sweep", ["--vary", "--engine", "--format", "-o", "--workers", "--scheduler", "--store", "--report", "--svg"]),
    ("margin", ["--param", "--engine", "--format", "--html"]),
])
def test_the_command_table_names_each_commands_options(command, words):
    row = _command_rows()[command]
    for word in words:
        assert re.search(rf"(?<![\w-]){re.escape(word)}(?![\w-])", row), f"{command}: {word} is not in {row}"
