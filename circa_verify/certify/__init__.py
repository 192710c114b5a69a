"""Certificates of verified plans and their independent checker (SEMANTICS.md section 5)."""
