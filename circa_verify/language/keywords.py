"""The keywords of the CIRCA domain language, by the terminals of its grammar.

INTERFACE.md section 1; ``grammar/circa.lark`` names each keyword by a
terminal, and a keyword written with ``-`` has a second terminal for its
``_`` spelling (``MIN_DELAY`` is ``MIN-DELAY``, ``MIN_DELAY_`` is
``MIN_DELAY``). The syntax-error explanations and the model builder read
these tables, so a keyword is spelled once.
"""

from __future__ import annotations

from .model import canon_name

__all__ = ["KEYWORD_TERMINALS", "TIMING_FIELDS", "KEYWORDS"]

#: Each keyword terminal of the grammar -> the keyword as the seed writes it.
KEYWORD_TERMINALS: dict[str, str] = {
    "NOT": "NOT",
    "ONE_OF": "ONE-OF",
    "ONE_OF_": "ONE-OF",
    "DOMAIN": "DOMAIN",
    "FEATURES": "FEATURES",
    "INITIAL": "INITIAL",
    "GOALS": "GOALS",
    "EVENT": "EVENT",
    "TEMPORAL": "TEMPORAL",
    "RELIABLE_TEMPORAL": "RELIABLE-TEMPORAL",
    "RELIABLE_TEMPORAL_": "RELIABLE-TEMPORAL",
    "ACTION": "ACTION",
    "PRECONDS": "PRECONDS",
    "POSTCONDS": "POSTCONDS",
    "MIN_DELAY": "MIN-DELAY",
    "MIN_DELAY_": "MIN-DELAY",
    "MAX_DELAY": "MAX-DELAY",
    "MAX_DELAY_": "MAX-DELAY",
    "WCET": "WORST-CASE-EXEC-TIME",
    "WCET_": "WORST-CASE-EXEC-TIME",
}

#: The terminals of the timing fields -> the field's canonical name.
TIMING_FIELDS: dict[str, str] = {
    terminal: KEYWORD_TERMINALS[terminal]
    for terminal in ("MIN_DELAY", "MIN_DELAY_", "MAX_DELAY", "MAX_DELAY_", "WCET", "WCET_")
}

#: The keywords by their canonical upper-case spelling (``MIN-DELAY`` and
#: ``MIN_DELAY`` are both ``MIN-DELAY``), for a keyword written where a name
#: was expected.
KEYWORDS: dict[str, str] = {canon_name(word).upper(): word for word in KEYWORD_TERMINALS.values()}
