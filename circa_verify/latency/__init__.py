"""The latency-bound engine: SEMANTICS.md section 4 on BDD node sets."""
