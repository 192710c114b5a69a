"""circa_verify: plan and formally verify hard real-time controllers in the
CIRCA model (Goldman, Musliner, Boddy and Krebsbach, "The CIRCA Model of
Planning and Execution").

The public API is :mod:`circa_verify.api`, imported here: ``verify``,
``load_domain``, ``load_plan``, ``synthesize``, ``compile_taps``,
``simulate``, ``export`` and ``check_certificate``, and the types they
return. The names in ``__all__`` are stable.

>>> import circa_verify as cv
>>> cv.verify("models/puma.yaml").verified
True
"""

from ._version import __version__
from .api import (
    BACKENDS,
    ENGINES,
    EXPORT_FORMATS,
    CertificateCheck,
    ExportedModel,
    certificate_text,
    check_certificate,
    compile_taps,
    export,
    load_domain,
    load_plan,
    simulate,
    synthesize,
    verify,
    write_certificate,
)
from .language.errors import CircaError, InputError, SourceLocation
from .language.model import Domain, Plan, Rule, Transition
from .results import Reason, Trace, TraceStep, Verdict
from .simulate.report import SimulationReport
from .synthesis.planner import SynthesisResult
from .synthesis.taps import TapReport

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
    # the choices
    "ENGINES",
    "BACKENDS",
    "EXPORT_FORMATS",
]
