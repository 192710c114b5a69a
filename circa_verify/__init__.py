"""circa_verify: plan and formally verify hard real-time controllers in the
CIRCA model (Goldman, Musliner, Boddy and Krebsbach, "The CIRCA Model of
Planning and Execution").

The public API is :mod:`circa_verify.api`, re-exported here: ``verify``,
``load_domain``, ``load_plan``, ``synthesize``, ``compile_taps``,
``simulate``, ``export`` and ``check_certificate``, and the types they
return. The names in ``__all__`` are stable; each is imported on first use.

>>> import circa_verify as cv
>>> cv.verify("models/puma.yaml").verified
True
"""

import importlib

from ._version import __version__

#: where each public name lives; loaded on first use, so that a command (or
#: ``import circa_verify.language.grammar``) pays only for the engines it runs
_HOMES = {
    **dict.fromkeys(["BACKENDS", "ENGINES", "EXPORT_FORMATS", "CertificateCheck", "ExportedModel",
                     "certificate_text", "check_certificate", "compile_taps", "export", "load_domain",
                     "load_plan", "simulate", "synthesize", "verify", "write_certificate"], "api"),
    **dict.fromkeys(["CircaError", "InputError", "SourceLocation"], "language.errors"),
    "ResourceLimitReached": "semantics.budget",
    **dict.fromkeys(["Domain", "Plan", "Rule", "Transition"], "language.model"),
    **dict.fromkeys(["GoalReport", "Reason", "Trace", "TraceStep", "Verdict"], "results"),
    "SimulationReport": "simulator.report",
    "SynthesisResult": "synthesis.planner",
    "TapReport": "synthesis.taps",
}


def __getattr__(name: str):
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'circa_verify' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))


__all__ = [
    "__version__",
    # the pipeline
    "load_domain",
    "load_plan",
    "verify",
    "write_certificate",
    "certificate_text",
    "synthesize",
    "compile_taps",
    "simulate",
    "export",
    "check_certificate",
    # what it returns
    "Verdict",
    "Trace",
    "TraceStep",
    "Reason",
    "GoalReport",
    "SynthesisResult",
    "TapReport",
    "SimulationReport",
    "ExportedModel",
    "CertificateCheck",
    # what it reads
    "Domain",
    "Plan",
    "Rule",
    "Transition",
    # errors
    "CircaError",
    "InputError",
    "SourceLocation",
    "ResourceLimitReached",
    # the choices
    "ENGINES",
    "BACKENDS",
    "EXPORT_FORMATS",
]
