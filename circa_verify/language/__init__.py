"""The domain language and plan files: text to the typed model (INTERFACE.md sections 1-2).

``grammar`` parses a ``.circa`` file, ``syntax_errors`` explains what it
cannot read, ``domain_builder`` checks the tree and builds the model
(``keywords`` spells the language's keywords once); ``plan`` reads plan
files and ``planwriter`` writes them; ``lint`` summarizes both; ``families``
generates scaled models. The codecs: ``times`` (every time, text <-> exact
Fraction), ``errors`` (located bad input) and ``trace_json`` (a
counterexample trace to JSON and back); ``files`` writes a file whole or not
at all; ``limits``: the size, digit and nesting limits of every file read,
and the one reader that keeps them.
"""
