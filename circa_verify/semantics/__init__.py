"""The definitions of SEMANTICS.md sections 1-4, each computed in one place."""
