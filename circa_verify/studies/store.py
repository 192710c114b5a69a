"""A study's results that last (issue 16, item 3): one sqlite file
(``--store FILE.sqlite``) holding every point answered, keyed by the plan
hash (sha256 of the domain and plan text), the engine and the parameter
values, so a rerun of the same study skips the points already stored and a
long study resumes after an interruption. Internal errors are stored too
but are run again on a rerun."""

from __future__ import annotations

import hashlib
import json
import sqlite3
from typing import Any, Iterator, Sequence

from ..language.errors import InputError

__all__ = ["plan_hash", "params_key", "PointStore"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS points (
    plan_hash TEXT NOT NULL,
    engine TEXT NOT NULL,
    params TEXT NOT NULL,
    plan TEXT NOT NULL,
    verdict TEXT NOT NULL,
    margin TEXT,
    seconds REAL,
    message TEXT,
    PRIMARY KEY (plan_hash, engine, params)
)"""


def plan_hash(domain_text: str, plan_text: str) -> str:
    """The study's inputs as one sha256: the domain's text, then the plan's."""
    digest = hashlib.sha256()
    for text in (domain_text, plan_text):
        data = text.encode("utf-8")
        digest.update(len(data).to_bytes(8, "big") + data)
    return digest.hexdigest()


def params_key(params: Sequence[tuple[str, str]]) -> str:
    """The stored form of a point's ``(selector, exact value)`` pairs."""
    return json.dumps([list(pair) for pair in params], separators=(",", ":"))


class PointStore:
    """The points of ``path`` (created if missing)."""

    def __init__(self, path: str) -> None:
        self.path = str(path)
        try:
            self._db = sqlite3.connect(self.path)
            self._db.execute(_SCHEMA)
            self._db.commit()
        except sqlite3.DatabaseError as error:
            raise InputError(f"--store {self.path}: not a sweep store ({error})",
                             hint="give a new file name, or a file an earlier sweep --store wrote") from None

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "PointStore":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def answered(self, digest: str, engine: str) -> dict[str, dict[str, Any]]:
        """The points stored for these inputs with an answer (not an
        internal error), by :func:`params_key`."""
        rows = self._db.execute("SELECT params, verdict, margin, seconds, message FROM points "
                                "WHERE plan_hash = ? AND engine = ? AND verdict != 'internal error'", (digest, engine))
        return {row[0]: {"verdict": row[1], "margin": row[2], "seconds": row[3], "message": row[4]} for row in rows}

    def put(self, digest: str, engine: str, params: str, plan: str, result: dict[str, Any]) -> None:
        """Keep one point (replacing an earlier answer for it), committed at once."""
        self._db.execute("INSERT OR REPLACE INTO points VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                         (digest, engine, params, plan, result["verdict"], result["margin"], result["seconds"],
                          result["message"]))
        self._db.commit()

    def studies(self) -> Iterator[tuple[str, str, str, list[tuple[list[list[str]], dict[str, Any]]]]]:
        """Everything stored: per ``(plan, plan hash, engine)``, the points
        as ``(params, result)`` in the order they were stored."""
        rows = self._db.execute("SELECT plan, plan_hash, engine, params, verdict, margin, seconds, message "
                                "FROM points ORDER BY rowid")
        grouped: dict[tuple[str, str, str], list] = {}
        for plan, digest, engine, params, verdict, margin, seconds, message in rows:
            grouped.setdefault((plan, digest, engine), []).append(
                (json.loads(params), {"verdict": verdict, "margin": margin, "seconds": seconds, "message": message}))
        for (plan, digest, engine), points in grouped.items():
            yield plan, digest, engine, points
