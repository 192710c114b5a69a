"""circa_verify: plan and formally verify hard real-time controllers in the
CIRCA model (Goldman, Musliner, Boddy and Krebsbach, "The CIRCA Model of
Planning and Execution")."""

__version__ = "0.1.0"
