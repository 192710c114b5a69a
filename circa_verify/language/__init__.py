"""The domain language and plan files: text to the typed model (INTERFACE.md sections 1-2)."""
