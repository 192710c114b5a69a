"""The public Python API: the pipeline of the ``circa-verify`` command as
functions (issue 11, item 3; INTERFACE.md section 3 names the commands).

Each function takes a path or the object already loaded from it, does one
stage of the pipeline and returns a result object; none prints, and none
writes a file unless asked to. Violations are results (``verified`` false,
with a :class:`~circa_verify.results.Trace`); bad input raises
:class:`~circa_verify.language.errors.InputError`, which names the file, line
and column (STYLE.md, habit 4). :mod:`circa_verify.cli` is argument parsing,
calls into this module, and rendering.

>>> import circa_verify as cv
>>> verdict = cv.verify("models/puma.yaml")
>>> verdict.verified, verdict.engine, verdict.trace is None
(True, 'latency', True)
>>> cv.verify("models/puma-slow.yaml").trace.reason.kind
'missed-preemption'
"""

from __future__ import annotations

import contextlib
import os
import time
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence, Union

from .language.errors import InputError, did_you_mean
from .language.grammar import load_domain as _load_domain_file
from .language.limits import load_json_file
from .language.model import Domain, Plan
from .language.plan import ENGINES
from .language.plan import load_plan as _load_plan_file
from .results import MarginReport, Trace, Verdict
from .semantics import budget as _budget
from .semantics.budget import ResourceLimitReached
from .symbolic import BACKENDS as _BDD_PACKAGES

if TYPE_CHECKING:
    from .simulator.report import SimulationReport
    from .studies import SweepReport
    from .synthesis.planner import SynthesisResult
    from .synthesis.taps import TapReport

# The engines (latency and zone), the certificate writer, the planner, the
# TAP compiler, the simulator, the exporters and the certificate checker are
# imported by the function that runs them (marked "deferred: startup time"):
# together they cost the command line most of a second at every start, and a
# command runs one of them.

__all__ = [
    "ENGINES",
    "BACKENDS",
    "EXPORT_FORMATS",
    "EXPORT_ENCODINGS",
    "load_domain",
    "load_plan",
    "engine_for",
    "verify",
    "write_certificate",
    "certificate_text",
    "certificate_path",
    "synthesize",
    "compile_taps",
    "simulate",
    "export",
    "check_certificate",
    "margins",
    "sweep",
    "require_controller",
    "ExportedModel",
    "CertificateCheck",
    "ResourceLimitReached",
]

#: The BDD packages ``backend=`` may name; ``auto`` picks the fastest installed.
BACKENDS: tuple[str, ...] = ("auto",) + tuple(_BDD_PACKAGES)
#: The model checkers :func:`export` writes for.
EXPORT_FORMATS: tuple[str, ...] = ("uppaal", "tchecker")
#: How :func:`export` writes the closed loop: ``symbolic`` (the default:
#: integer variables, one edge per transition and outcome) or ``states``
#: (one location per reachable location of the closed loop).
EXPORT_ENCODINGS: tuple[str, ...] = ("symbolic", "states")

PathLike = Union[str, "os.PathLike[str]"]


# -- loading -----------------------------------------------------------------

def load_domain(domain: PathLike | Domain | Plan) -> Domain:
    """The domain of a ``.circa`` file (INTERFACE.md section 1).

    Parameters
    ----------
    domain : path, Domain or Plan
        A domain file; a :class:`~circa_verify.language.model.Domain` is returned as it
        is, and a :class:`~circa_verify.language.model.Plan` gives its domain.

    Raises
    ------
    InputError
        The file is missing or unreadable, or a syntax or name error, located
        at its line and column.

    Examples
    --------
    >>> domain = load_domain("models/puma.circa")
    >>> "push-emergency-button" in {t.name for t in domain.transitions}
    True
    """
    if isinstance(domain, Domain):
        return domain
    if isinstance(domain, Plan):
        return domain.domain
    return _load_domain_file(_path_text(domain, "domain"))


def load_plan(plan: PathLike | Plan) -> Plan:
    """The plan of a ``.yaml`` plan file, with the domain it names
    (INTERFACE.md section 2); a :class:`~circa_verify.language.model.Plan` is returned
    as it is.

    Raises
    ------
    InputError
        The plan or its domain is missing or malformed, located at its line
        and column.

    Examples
    --------
    >>> plan = load_plan("models/puma.yaml")
    >>> plan.domain.path, len(plan.rules), plan.certificate
    ('models/puma.circa', 5, '../proofs/puma.cert.json')
    """
    if isinstance(plan, Plan):
        return plan
    return _load_plan_file(_path_text(plan, "plan"))


def _path_text(value: Any, what: str) -> str:
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value)
    raise TypeError(f"a {what} is a path or a loaded {what.capitalize()}, not {type(value).__name__}")


# -- verification ------------------------------------------------------------

def engine_for(plan: Plan, engine: str | None = None) -> str:
    """The engine a run uses: ``engine`` if given, else the plan's
    ``engine:`` key, else ``latency`` (INTERFACE.md section 3).

    Raises
    ------
    InputError
        ``engine`` is not one of :data:`ENGINES` (the message lists them).

    Examples
    --------
    >>> engine_for(load_plan("models/puma.yaml")), engine_for(load_plan("models/puma.yaml"), "zone")
    ('latency', 'zone')
    """
    chosen = engine or plan.engine or "latency"
    if chosen not in ENGINES:
        raise InputError(f"unknown engine {chosen!r}: {did_you_mean(chosen, ENGINES, 'engines')}",
                         hint="the engines: " + ", ".join(ENGINES))
    return chosen


def _check_backend(backend: str) -> None:
    if backend not in BACKENDS:
        raise InputError(f"unknown backend {backend!r}: {did_you_mean(backend, BACKENDS, 'backends')}",
                         hint="the backends: " + ", ".join(BACKENDS))


#: What might answer when a search stops at a limit, per stage (INTERFACE.md section 3).
_INSTEAD = {
    "zone": "the latency engine (--engine latency) decides the seed's model on BDDs without enumerating "
            "states, and --engine exact answers from its proof when it verifies; or allow more with "
            "--max-memory SIZE / --timeout SECONDS",
    "exact": "the exact verdict runs the latency engine, then (unless it verifies) the zone search; "
             "--engine latency alone decides the seed's model (sound, but a violation there may be "
             "pessimism); or allow more with --max-memory SIZE / --timeout SECONDS",
    "latency": "allow more with --max-memory SIZE / --timeout SECONDS",
    "synth": "allow more with --max-memory SIZE / --timeout SECONDS, or plan a smaller domain "
             "(an INITIAL, fewer features)",
    "export": "--encoding states enumerates every reachable location: the default --encoding symbolic "
              "does not; --engine latency verifies without enumerating states",
    "simulate": "fewer --runs or a shorter --horizon, or allow more with --timeout SECONDS",
    "check": "allow more with --max-memory SIZE / --timeout SECONDS",
    "margin": "fewer parameters (--param KIND(NAME)), --engine latency (its structure needs fewer "
              "verifications), or allow more with --max-memory SIZE / --timeout SECONDS",
}


@contextlib.contextmanager
def _limits(stage: str, max_memory: int | None, timeout: float | Fraction | None):
    """Run the block under the resource budget (:mod:`circa_verify.semantics.budget`):
    the given limits, else the budget already in force (the command line's,
    whose timeout each search gets in full), else the default one. A search stopped at a limit raises
    :class:`ResourceLimitReached` saying what might answer instead."""
    outer = _budget.current()
    for name, value in (("max_memory", max_memory), ("timeout", timeout)):
        if value is not None and not value > 0:
            raise InputError(f"{name} must be positive, not {value}")
    if max_memory is None and timeout is None:
        chosen = outer.for_search() if outer is not None else _budget.default_budget()
    else:
        chosen = _budget.Budget(max_memory if max_memory is not None else _budget.default_max_memory(),
                                None if timeout is None else float(timeout))
    try:
        with _budget.active(chosen):
            yield chosen
    except ResourceLimitReached as stop:
        if not stop.instead:
            stop.instead = _INSTEAD[stage]
        raise


def certificate_path(plan: Plan) -> str | None:
    """Where the plan's ``certificate:`` key puts its certificate (relative
    to the plan file), or None when it names none.

    >>> certificate_path(load_plan("models/puma.yaml"))
    'proofs/puma.cert.json'
    """
    if not plan.certificate:
        return None
    return os.path.normpath(Path(plan.path).parent / plan.certificate)


def verify(plan: PathLike | Plan | SynthesisResult, engine: str | None = None, backend: str = "auto", *,
           evidence: bool = True, certificate: PathLike | None = None,
           progress: Callable[[int, int], None] | None = None, max_memory: int | None = None,
           timeout: float | Fraction | None = None) -> Verdict:
    """Verify a plan: the verdict ``circa-verify PLAN.yaml`` prints.

    Parameters
    ----------
    plan : path, Plan or SynthesisResult
        The plan to verify. A plan without a controller is synthesized first,
        as the command line does (:func:`synthesize`, with the plan's test
        time); the verdict's ``synthesis`` then holds the planner's result,
        and when no controller is found the verdict is not verified, has no
        trace, and ``synthesis.why`` says why. A :class:`SynthesisResult`
        with a plan is verified as synthesized.
    engine : {"latency", "zone", "exact"}, optional
        ``latency``: the seed's latency bounds (SEMANTICS.md section 4);
        ``zone``: the exact dense-time semantics (section 3); ``exact``: the
        zone engine's verdict by the fastest sound route (the latency proof
        when the bounds verify, else a zone search; ``Verdict.route`` says
        which answered). Default: the plan's ``engine:`` key, else ``latency``.
    backend : {"auto", "cudd", "autoref", "pyeda"}
        The BDD package of the latency engine (its verdict does not depend on
        it); ``auto`` picks the fastest installed.
    evidence : bool
        Keep the engine's evidence and make the certificate of a verified
        plan (``Verdict.certificate``). False skips that work.
    certificate : path, optional
        Write the certificate of a verified plan to this path (nothing is
        written otherwise, and nothing for a violation).
    progress : callable, optional
        ``progress(explored, waiting)``, called now and then by the zone
        engine's search.
    max_memory, timeout : optional
        Resource limits of the search: bytes of resident memory (default 3/4
        of the machine's, or of its cgroup's limit) and seconds (default
        none). A search that passes one raises :class:`ResourceLimitReached`
        (no verdict).

    Returns
    -------
    Verdict
        ``verified``; ``trace``, the counterexample of a violation;
        ``stats``, the engine's figures; ``certificate``, the certificate of a
        verified plan as JSON-ready data (:func:`certificate_text` gives its
        bytes), its paths relative to ``certificate``, else to the plan's
        ``certificate:``, else to the plan's folder (None without evidence,
        or when the plan or domain is not a file); ``plan``, the plan
        verified (the synthesized one, if any); ``synthesis``; ``slack``,
        the tightest preemption of a verified plan
        (:class:`~circa_verify.results.Slack`, None when nothing must be
        preempted; :meth:`Verdict.below_margin` is ``--min-margin``).

    Raises
    ------
    InputError
        Bad input (a located error), or an unknown engine or backend.
    ResourceLimitReached
        The search stopped at ``max_memory`` or ``timeout``: which limit, how
        far it got, and what might answer instead.

    Examples
    --------
    >>> verdict = verify("models/puma.yaml", engine="zone")
    >>> verdict.verified, sorted(verdict.certificate["files"])
    (True, ['domain', 'plan'])
    >>> step = verify("models/puma-slow.yaml").trace.steps[0]
    >>> step.transition
    'part-arrives'
    >>> slack = verify("models/puma.yaml", evidence=False).slack
    >>> slack.transition, slack.value, slack.lmin - slack.dmax
    ('emergency-failure', Fraction(3, 10), Fraction(3, 10))
    >>> goals = verify("models/rover.yaml", engine="zone").goals
    >>> goals.reachable, [s.transition for s in goals.steps]
    (True, ['release-brake', 'start-drive'])
    """
    synthesis = None
    if not isinstance(plan, (str, os.PathLike, Plan)):
        from .synthesis.planner import SynthesisResult  # deferred: startup time

        synthesis = plan if isinstance(plan, SynthesisResult) else None
    if synthesis is not None:
        if synthesis.plan is None:
            raise InputError("the planner found no controller to verify: verify(result) needs result.plan")
        loaded = synthesis.plan
    else:
        loaded = load_plan(plan)
    chosen = engine_for(loaded, engine)
    _check_backend(backend)
    with _limits(chosen, max_memory, timeout):
        return _verify(loaded, chosen, backend, synthesis, evidence or certificate is not None, certificate, progress)


def _verify(loaded: Plan, chosen: str, backend: str, synthesis: SynthesisResult | None, evidence: bool,
            certificate: PathLike | None, progress: Callable[[int, int], None] | None) -> Verdict:
    if loaded.rules is None:
        synthesis = synthesize(loaded, backend=backend)
        if synthesis.plan is None:
            return Verdict(chosen, False, synthesis=synthesis)
        loaded = synthesis.plan
    started = time.perf_counter()
    if chosen == "latency":
        from .latency.engine import verify_latency  # deferred: startup time

        verdict = verify_latency(loaded, backend=backend, evidence=evidence)
    elif chosen == "exact":
        from .zones.exact import verify_exact  # deferred: startup time

        verdict = verify_exact(loaded, backend=backend, evidence=evidence, progress=progress)
    else:
        from .zones.engine import verify_zone  # deferred: startup time

        verdict = verify_zone(loaded, evidence=evidence, progress=progress)
    verdict.stats.setdefault("seconds", round(time.perf_counter() - started, 6))
    verdict.plan = loaded
    verdict.synthesis = synthesis
    if verdict.verified and evidence:
        where = os.fspath(certificate) if certificate is not None else certificate_path(loaded)
        if where is None:
            where = str(Path(loaded.path).parent / "certificate.json")
        from .certify.certificate import certificate_data  # deferred: startup time

        try:
            verdict.certificate = certificate_data(loaded, verdict, where, synthesized=synthesis is not None)
        except (OSError, InputError):
            verdict.certificate = None   # a plan built in memory: no file to hash
    if certificate is not None and verdict.verified:
        write_certificate(verdict, certificate)
    return verdict


def certificate_text(certificate: Mapping[str, Any]) -> str:
    """The bytes of a certificate file (sorted keys, fixed layout), as
    ``--cert`` writes them: ``certificate_text(verify(plan).certificate)``."""
    from .certify.certificate import certificate_text as _certificate_text  # deferred: startup time

    return _certificate_text(dict(certificate))


def write_certificate(verdict: Verdict, path: PathLike) -> None:
    """Write the certificate of a verified :func:`verify` verdict to
    ``path`` (INTERFACE.md section 4): the same bytes for the same inputs,
    its domain and plan paths relative to ``path``.

    Raises
    ------
    ValueError
        The verdict is a violation, or was made with ``evidence=False``.
    """
    if verdict.plan is None:
        raise ValueError("only a verdict of verify() carries the plan its certificate names")
    from .certify.certificate import certificate_data, certificate_files  # deferred: startup time
    from .certify.certificate import write_certificate_data  # deferred: startup time

    data = verdict.certificate
    if data is None or data.get("files") != certificate_files(verdict.plan, path):
        # made for another folder (or not made): the evidence is written again, relative to this one
        data = certificate_data(verdict.plan, verdict, path, synthesized=verdict.synthesis is not None)
    write_certificate_data(data, path)


# -- synthesis, TAPs, simulation, export --------------------------------------

def synthesize(domain: PathLike | Domain | Plan, *, backend: str = "auto", abstraction: bool = True,
               test_time: Fraction | None = None, max_memory: int | None = None,
               timeout: float | Fraction | None = None) -> SynthesisResult:
    """Synthesize a controller by Dynamic Abstraction Planning (seed,
    "Dynamic Abstraction Planning"), compile its TAPs and schedule them.

    Parameters
    ----------
    domain : path, Domain or Plan
        A domain file or Domain; or a Plan, whose domain is planned with the
        plan's test time, the result's ``plan`` then keeping the plan's path,
        engine and certificate (what :func:`verify` verifies).
    abstraction : bool
        False runs the classic CIRCA planner over concrete states (baseline).
    test_time : Fraction, optional
        The time one TAP test takes (default: the plan's, else 0).
    max_memory, timeout : optional
        Resource limits, as for :func:`verify`.

    Returns
    -------
    SynthesisResult
        ``plan`` (None when no controller was found, ``why`` then says why)
        and ``stats``.

    Examples
    --------
    >>> result = synthesize("models/puma.circa")
    >>> result.found, result.plan.rules[0].action
    (True, 'pack-part-in-box')
    """
    from .synthesis.planner import synthesize as _synthesize, with_plan_settings  # deferred: startup time

    _check_backend(backend)
    if isinstance(domain, Plan):
        with _limits("synth", max_memory, timeout):
            result = _synthesize(domain.domain, backend=backend, abstraction=abstraction,
                                 test_time=domain.schedule.test_time if test_time is None else test_time)
        if result.plan is None:
            return result
        return replace(result, plan=with_plan_settings(result.plan, domain))
    loaded = load_domain(domain)
    with _limits("synth", max_memory, timeout):
        return _synthesize(loaded, backend=backend, abstraction=abstraction,
                           test_time=Fraction(0) if test_time is None else test_time)


#: What each stage that needs a controller says of a plan without one:
#: (what the controller is for, the hint).
_NO_CONTROLLER = {
    "taps": ("to compile into TAPs", "run 'circa-verify synth {domain} -o PLAN.yaml' first (synth compiles its TAPs)"),
    "export": ("to export", "run 'circa-verify synth' first"),
    "simulate": ("to simulate", "run 'circa-verify synth' first"),
    "sweep": ("to sweep", "run 'circa-verify synth {domain} -o PLAN.yaml' first, then sweep that plan"),
}


def require_controller(plan: Plan, stage: str) -> Plan:
    """``plan``, or a located InputError when it has no controller for
    ``stage`` (``taps``, ``export`` or ``simulate``)."""
    if plan.rules is None:
        purpose, hint = _NO_CONTROLLER[stage]
        raise InputError(f"{plan.path} has no controller {purpose}", hint=hint.format(domain=plan.domain.path))
    return plan


def compile_taps(plan: PathLike | Plan, *, backend: str = "auto", max_memory: int | None = None,
                 timeout: float | Fraction | None = None) -> TapReport:
    """The plan's controller as TAPs with minimized tests, Max-per and
    Runtime (seed, Fig. 3), scheduled into a loop and re-verified.

    Returns
    -------
    TapReport
        ``taps``, ``schedule``, ``compiled`` (the plan of the TAPs and loop),
        ``schedulable`` (false is a result, with ``problem`` saying why).

    Raises
    ------
    InputError
        Bad input, or a plan without a controller.

    Examples
    --------
    >>> report = compile_taps("models/puma.yaml")
    >>> report.schedulable, len(report.taps)
    (True, 5)
    """
    from .synthesis.taps import compile_taps as _compile_taps  # deferred: startup time

    loaded = load_plan(plan)
    require_controller(loaded, "taps")
    _check_backend(backend)
    with _limits("latency", max_memory, timeout):
        return _compile_taps(loaded, backend=backend)


def simulate(plan: PathLike | Plan, *, runs: int = 1000, seed: int = 0, horizon: Fraction | None = None,
             replay: PathLike | Mapping[str, Any] | Trace | None = None,
             event_mean: Fraction | None = None, temporal_mean: Fraction | None = None,
             temporal_shape: str = "exponential", bound_probability: float = 0.05,
             progress: Callable[[int], None] | None = None, max_memory: int | None = None,
             timeout: float | Fraction | None = None, workers: int | None = None,
             scheduler: str | None = None) -> SimulationReport:
    """Run the plan's TAP loop against a randomized world (SEMANTICS.md
    section 3), or drive the world along a zone-engine counterexample.

    Parameters
    ----------
    runs, seed : int
        Independent runs; the same seed gives the same runs.
    horizon : Fraction, optional
        Simulated seconds per run (default: 3 times the largest finite bound).
    replay : path, trace JSON data or Trace, optional
        Replay this counterexample (``circa-verify PLAN --engine zone
        --format json``) instead of random runs; ``report.replay`` then says
        whether each step fits the world.
    event_mean, temporal_mean, temporal_shape, bound_probability
        The distributions of the random delays.
    progress : callable, optional
        ``progress(done)``, called now and then with the runs done.
    workers, scheduler : optional
        Seeded batches on ``workers`` local processes or the Dask cluster at
        ``scheduler``: the same report (:mod:`circa_verify.studies.campaign`).
    max_memory, timeout : optional
        Resource limits, as for :func:`verify`; a simulation stopped at one
        raises :class:`ResourceLimitReached` saying how many runs were
        completed and whether any failed. More than
        :data:`~circa_verify.simulator.timing.MAX_RUNS` runs, or more than
        :data:`~circa_verify.simulator.timing.MAX_LOOP_TURNS` turns of the
        TAP loop in all, is refused (InputError) before any run.

    Returns
    -------
    SimulationReport
        ``runs``, ``failures`` (failing runs are results, with ``traces``).

    Examples
    --------
    >>> report = simulate("models/puma.yaml", runs=20, seed=1)
    >>> report.runs, report.failures
    (20, 0)
    """
    from .language.trace_json import trace_from_data  # deferred: startup time
    from .simulator.engine import simulate as _simulate  # deferred: startup time
    from .simulator.replay import replay_trace  # deferred: startup time

    loaded = require_controller(load_plan(plan), "simulate")
    if replay is not None:
        if isinstance(replay, Trace):
            return replay_trace(loaded, replay)
        source = "the replay data" if isinstance(replay, Mapping) else os.fspath(replay)
        data = replay if isinstance(replay, Mapping) else _read_json(source, "trace")
        return replay_trace(loaded, trace_from_data(data, source), source)
    options = dict(horizon=horizon, event_mean=event_mean, temporal_mean=temporal_mean,
                   temporal_shape=temporal_shape, bound_probability=bound_probability)
    if workers is not None or scheduler is not None:
        from .studies.campaign import run_campaign  # deferred: startup time

        return run_campaign(loaded, runs=runs, seed=seed, options=options, workers=workers, scheduler=scheduler,
                            progress=progress)
    with _limits("simulate", max_memory, timeout):
        return _simulate(loaded, runs=runs, seed=seed, progress=progress, **options)


@dataclass(frozen=True)
class ExportedModel:
    """The closed loop as a model checker's input (:func:`export`): the
    ``model`` text, and for UPPAAL the ``query`` file's text."""

    format: str
    model: str
    query: str | None = None


def export(plan: PathLike | Plan, to: str, *, encoding: str = "symbolic", max_memory: int | None = None,
           timeout: float | Fraction | None = None) -> ExportedModel:
    """The closed loop of SEMANTICS.md section 3 as a UPPAAL XML model (with
    its query) or a TChecker model; nothing is written. ``encoding``
    (:data:`EXPORT_ENCODINGS`): ``symbolic`` writes features as bounded
    integers and one edge per transition and outcome, so the model grows
    with the domain and the controller; ``states`` enumerates every
    reachable location of the closed loop.

    Examples
    --------
    >>> exported = export("models/puma.yaml", "tchecker")
    >>> exported.model.startswith("#"), exported.query is None
    (True, True)
    """
    from .exporters.tchecker import export_tchecker  # deferred: startup time
    from .exporters.uppaal import export_uppaal  # deferred: startup time

    if to not in EXPORT_FORMATS:
        raise InputError(f"unknown export format {to!r}: {did_you_mean(to, EXPORT_FORMATS, 'formats')}")
    if encoding not in EXPORT_ENCODINGS:
        raise InputError(f"unknown export encoding {encoding!r}: "
                         f"{did_you_mean(encoding, EXPORT_ENCODINGS, 'encodings')}")
    loaded = require_controller(load_plan(plan), "export")
    with _limits("export", max_memory, timeout):   # the states encoding enumerates every reachable location
        if to == "tchecker":
            return ExportedModel(to, export_tchecker(loaded, encoding))
        model, query = export_uppaal(loaded, encoding)
        return ExportedModel(to, model, query)


# -- margins ----------------------------------------------------------------------

def margins(plan: PathLike | Plan, engine: str | None = None, *, params: Sequence[str] | None = None,
            backend: str = "auto", max_memory: int | None = None,
            timeout: float | Fraction | None = None) -> MarginReport:
    """Per timing parameter, the exact critical value where the verdict
    changes, all other parameters held (issue 14, item 1;
    :mod:`circa_verify.margins`): moving the way that hurts a verified plan,
    the way that helps a failing one (repair hints).

    Parameters
    ----------
    plan : path or Plan
        A plan without a controller is synthesized first (as :func:`verify`
        does) and the synthesized controller's margins are computed
        (``stats["synthesized"]``); when none is found the report's verdict
        is ``no plan found``, with no margins.
    engine : {"latency", "zone", "exact"}, optional
        As for :func:`verify`.
    params : list of str, optional
        The parameters, as ``--param`` names them (``wcet(grab)``,
        ``min-delay(emergency-failure)``, ``test-time``); default: all.
    max_memory, timeout : optional
        Resource limits of the whole computation (every verification).

    Returns
    -------
    MarginReport
        ``verdict``; ``margins``, one :class:`~circa_verify.results.Margin`
        per parameter (``critical`` exact, None when the verdict never
        changes in the legal range; ``critical_verdict``, the verdict *at*
        it; ``method``); ``stats`` (``verifications``, ``seconds``).

    Raises
    ------
    InputError
        Bad input, an unknown engine or backend, or a ``params`` entry that
        names no parameter of the plan (with the closest names).

    Examples
    --------
    >>> report = margins("models/puma.yaml", params=["min-delay(emergency-failure)"])
    >>> m = report.margins[0]
    >>> report.verdict, m.value, m.critical, m.critical_verdict
    ('verified', Fraction(30, 1), Fraction(297, 10), 'violation')
    """
    from .margins import plan_margins, select_parameters  # deferred: startup time

    loaded = load_plan(plan)
    chosen = engine_for(loaded, engine)
    _check_backend(backend)
    with _limits("margin", max_memory, timeout):
        synthesized = loaded.rules is None
        if synthesized:
            result = synthesize(loaded, backend=backend)
            if result.plan is None:
                why = result.why.message if result.why is not None else "no controller found"
                return MarginReport(loaded.path, chosen, "no plan found", [], {"synthesized": True, "why": why})
            loaded = result.plan
        selected = select_parameters(loaded, params)

        def run(candidate: Plan) -> Verdict:
            return verify(candidate, chosen, backend, evidence=False)

        try:
            report = plan_margins(loaded, chosen, run, selected)
        except ResourceLimitReached as stop:
            stop.instead = _INSTEAD["margin"]   # the whole computation stopped, not one search
            raise
    report.stats["synthesized"] = synthesized
    return report


def sweep(plan: PathLike, vary: Sequence[str], engine: str | None = None, *, backend: str = "auto",
          workers: int | None = None, scheduler: str | None = None, store: PathLike | None = None,
          progress: Callable[[SweepReport], None] | None = None) -> SweepReport:
    """Verify ``plan`` at every point of the grid ``vary`` names (the kinds
    of :func:`margins`: ``"min-delay(alarm-3-missed)=30s..40s/1s"``,
    ``"wcet(a)=1s,1.5s"``), each point by :func:`verify` on a Dask worker: a
    local pool of ``workers`` processes (default one per core) or the
    cluster at ``scheduler``; ``store`` (sqlite) keeps the points and skips
    those already there (issue 16, :mod:`circa_verify.studies`).

    >>> report = sweep("models/puma.yaml", ["test-time=10ms,1s"], workers=1)
    >>> [(p.params["test-time"], p.verdict, p.margin) for p in report.points]
    [('1/100', 'verified', Fraction(3, 10)), ('1', 'violation', None)]
    """
    from .studies import parse_axes, run_sweep  # deferred: startup time

    loaded = require_controller(load_plan(plan), "sweep")
    chosen = engine_for(loaded, engine)
    _check_backend(backend)
    return run_sweep(loaded, parse_axes(vary, loaded), chosen, backend, verify, workers=workers,
                     scheduler=scheduler, store=None if store is None else os.fspath(store), progress=progress)

# -- re-checking -----------------------------------------------------------------

@dataclass(frozen=True)
class CertificateCheck:
    """What :func:`check_certificate` found for one file: ``kind`` is
    ``certificate`` or ``counterexample``; ``valid`` (a certificate that
    proves its plan, or a counterexample that reaches failure); ``message``
    names the first failing condition, or sums up."""

    path: str
    kind: str
    valid: bool
    message: str


def check_certificate(certificate: PathLike | Mapping[str, Any], *, plan: PathLike | Plan | None = None,
                      base: PathLike | None = None, max_memory: int | None = None,
                      timeout: float | Fraction | None = None) -> CertificateCheck:
    """Re-check a certificate against the files it names, without search
    (SEMANTICS.md section 5); a zone counterexample (``--engine zone --format
    json``) is replayed against the exact semantics instead. Valid means
    that nothing in the file is false: every field is what the checker
    recomputes (:mod:`circa_verify.certify.checker`,
    :mod:`circa_verify.certify.counterexample`).

    Parameters
    ----------
    certificate : path or dict
        A certificate (latency or zone) or a counterexample, as a file or as
        the JSON data read from one.
    plan : path or Plan, optional
        The plan a counterexample belongs to (default: the one it names).
    base : path, optional
        For data: the folder its relative paths start from (default: the
        current folder). A file's own folder is used for a file.

    Raises
    ------
    InputError
        The file is unreadable or not JSON (located), or a counterexample's
        plan cannot be found.

    Examples
    --------
    >>> check = check_certificate("proofs/puma.cert.json")
    >>> check.kind, check.valid
    ('certificate', True)
    """
    with _limits("check", max_memory, timeout):
        return _check_certificate(certificate, plan, base)


def _check_certificate(certificate: PathLike | Mapping[str, Any], plan: PathLike | Plan | None,
                       base: PathLike | None) -> CertificateCheck:
    if isinstance(certificate, Mapping):
        path, data = "<data>", dict(certificate)
        folder = Path(os.fspath(base)) if base is not None else Path(".")
    else:
        path = os.fspath(certificate)
        data = _read_json(path, "certificate") if path.endswith(".json") else None
        folder = Path(path).parent
    if data is not None and _is_counterexample(data):
        valid, message = _check_counterexample(path, data, plan, folder)
        return CertificateCheck(path, "counterexample", valid, message)
    if data is not None and not isinstance(data, dict):
        raise InputError(f"{path}: not a JSON certificate (top level is not an object)")
    # a .json file is read once: the certificate already loaded is checked
    from .certify.checker import check_certificate as _check_certificate_file  # deferred: startup time
    from .certify.checker import check_certificate_data  # deferred: startup time

    result = _check_certificate_file(path) if data is None else check_certificate_data(data, folder)
    return CertificateCheck(path, "certificate", result.ok, result.message)


def _read_json(path: str, what: str) -> Any:
    """A JSON file the user gave (a certificate, a trace to replay), within
    the limits of :mod:`circa_verify.language.limits`; bad input is located."""
    return load_json_file(path, what, hint=f"a {what} file is JSON, as circa-verify writes it")


def _is_counterexample(data: Any) -> bool:
    return isinstance(data, dict) and "evidence" not in data and ("trace" in data or "steps" in data)


def _check_counterexample(path: str, data: dict, plan: PathLike | Plan | None, folder: Path) -> tuple[bool, str]:
    """Replay a zone counterexample against SEMANTICS.md section 3: (valid, what was found)."""
    from .certify.counterexample import check_counterexample_data  # deferred: startup time
    from .language.trace_json import trace_from_data  # deferred: startup time

    if plan is None:
        named = data.get("plan")
        if not isinstance(named, str):
            raise InputError(f"{path} names no plan", hint="give it with --plan PLAN.yaml")
        candidates = [Path(named), folder / named]
        plan = next((str(c) for c in candidates if os.path.exists(c)), None)   # a name too long is not found
        if plan is None:
            raise InputError(f"{path} names the plan {named}, which is not found", hint="give it with --plan PLAN.yaml")
    loaded = load_plan(plan)
    trace = trace_from_data(data, path)
    if trace.engine != "zone":
        raise InputError(f"{path} is a {trace.engine} counterexample: check replays zone counterexamples only",
                         hint="write one with: circa-verify PLAN.yaml --engine zone --format json")
    return check_counterexample_data(data, loaded, trace)
