"""Synthesis: the Dynamic Abstraction Planner, the classic planner, the TAP compiler and scheduler."""
