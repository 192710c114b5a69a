"""Fixtures every test module may use (the cases and the table are described
in ``casebook.py``).

Golden files: ``tests/golden/`` holds what a user sees (``latency-<case>.txt``
and ``.json``, the printed verdicts) and what a model checker reads
(``export-<case>.tck``, ``.xml``, ``.q``). After an intended change,
regenerate them with the one switch::

    python -m pytest tests --update-golden

and review the diff (``git diff tests/golden``) before committing it.

Fixtures:

- ``cases``: the folder ``tests/cases``;
- ``case``: ``case("ghost.yaml")`` loads that plan of ``tests/cases``;
- ``work``: a fresh temporary folder holding a copy of every case (for tests
  that write files next to the plans or edit a domain);
- ``golden``: ``golden("latency-ghost.txt", text)`` asserts ``text`` equals
  the golden file, or rewrites it under ``--update-golden``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import pytest

from casebook import CASES, GOLDEN, copy_cases
from circa_verify.language.plan import load_plan


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true", default=False,
                     help="rewrite the golden files of tests/golden with what the code prints now")


@pytest.fixture(scope="session")
def cases() -> Path:
    """The folder of the shared cases."""
    return CASES


@pytest.fixture(scope="session")
def case() -> Callable:
    """Load a plan of ``tests/cases`` by its file name."""
    def load(name: str):
        return load_plan(str(CASES / name))
    return load


@pytest.fixture()
def work(tmp_path: Path) -> Path:
    """A temporary folder with every case copied in."""
    return copy_cases(tmp_path)


@pytest.fixture()
def golden(request: pytest.FixtureRequest) -> Callable[[str, str], None]:
    """Compare a text with its golden file (``--update-golden`` rewrites it)."""
    update = request.config.getoption("--update-golden")

    def check(name: str, text: str) -> None:
        path = GOLDEN / name
        if update:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        assert path.exists(), f"missing golden file {path} (run pytest with --update-golden)"
        assert text == path.read_text(), f"{name} differs from its golden file (pytest --update-golden rewrites it)"
    return check
