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

# defined before the API is imported: the certificate writer and the CI
# formats read it while the package initializes
__version__ = "0.1.0"

from .api import (  # noqa: E402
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
from .language.errors import CircaError, InputError, SourceLocation  # noqa: E402
from .model import Domain, Plan, Rule, Transition  # noqa: E402
from .results import Reason, Trace, TraceStep, Verdict  # noqa: E402
from .simulate.engine import SimulationReport  # noqa: E402
from .synthesis.dap import SynthesisResult  # noqa: E402
from .synthesis.taps import TapReport  # noqa: E402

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
