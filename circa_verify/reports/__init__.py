"""Renderers: verdicts and traces as text, JSON, SARIF, JUnit, DOT, SVG and timelines."""
