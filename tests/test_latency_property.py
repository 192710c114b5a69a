"""Property: on random small domains and controllers, the latency engine's
verdict is the verdict of the obviously-correct reference of section 4, on
every installed BDD backend, with and without the coarse pass; every
counterexample replays on the explicit finest plan graph, and every proof
yields a certificate the separate checker accepts."""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

from hypothesis import HealthCheck, given, settings

import circa_verify.latency.timed as latency
from circa_verify.certify.certificate import write_certificate
from circa_verify.certify.checker import check_certificate
from circa_verify.latency.engine import verify_latency
from circa_verify.semantics.plangraph import explicit_plan_graph
from circa_verify.symbolic import available_backends

sys.path.insert(0, str(Path(__file__).parent))
from reference_latency import reference_verdict  # noqa: E402
from test_latency import replay  # noqa: E402
import random_plans  # noqa: E402

BACKENDS = available_backends()
TIMES = [Fraction(1, 2), Fraction(1), Fraction(2), Fraction(3), Fraction(5), Fraction(8), Fraction(12)]


def plans():
    return random_plans.plans(times=TIMES, wcets=TIMES[:3])


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(plans())
def test_engine_equals_reference(plan):
    expected, why = reference_verdict(plan)
    graph = explicit_plan_graph(plan)
    assert graph.verified is expected, why
    for backend in BACKENDS:
        for coarse in (True, False):
            verdict = verify_latency(plan, backend=backend, coarse=coarse)
            assert verdict.verified is expected, (backend, coarse, why)
            if not verdict.verified:
                replay(graph, verdict.trace)
    # the bounds evaluated on enumerated nodes instead of threshold sets
    saved = latency.MAX_THRESHOLDS
    latency.MAX_THRESHOLDS = 0
    try:
        verdict = verify_latency(plan, coarse=False)
    finally:
        latency.MAX_THRESHOLDS = saved
    assert verdict.verified is expected, ("enumerated bounds", why)
    if not verdict.verified:
        replay(graph, verdict.trace)


ZERO_TIMES = [Fraction(0), Fraction(1), Fraction(2), Fraction(3)]


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_plans.plans(times=ZERO_TIMES, wcets=ZERO_TIMES[:2], need_temporal=True))
def test_zero_second_times_equal_the_reference(plan):
    """Times of 0 s (an instant action, so nodes of dwell 0): a node of
    dwell 0 weighs what its heaviest enabling predecessor weighs, so the
    threshold sets close over such nodes (they once raised an internal
    error); the verdict is the reference's, enumerated or symbolic."""
    expected, why = reference_verdict(plan)
    verdict = verify_latency(plan, backend=BACKENDS[0])
    assert verdict.verified is expected, why
    saved = latency.MAX_THRESHOLDS
    latency.MAX_THRESHOLDS = 0
    try:
        assert verify_latency(plan, coarse=False).verified is expected, ("enumerated bounds", why)
    finally:
        latency.MAX_THRESHOLDS = saved


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(plans())
def test_every_proof_is_a_valid_certificate(tmp_path_factory, plan):
    expected, _ = reference_verdict(plan)
    if not expected:
        return
    folder = tmp_path_factory.mktemp("cert")
    domain_file = folder / "random.circa"
    plan_file = folder / "random.yaml"
    domain_file.write_text("; generated\n")
    plan_file.write_text("# generated\n")
    from dataclasses import replace

    located = replace(plan, path=str(plan_file), domain=replace(plan.domain, path=str(domain_file)))
    import circa_verify.certify.checker as checker_module

    for coarse, thresholds in ((True, latency.MAX_THRESHOLDS), (False, latency.MAX_THRESHOLDS), (False, 0)):
        saved = latency.MAX_THRESHOLDS
        latency.MAX_THRESHOLDS = thresholds
        try:
            verdict = verify_latency(located, coarse=coarse, evidence=True)
        finally:
            latency.MAX_THRESHOLDS = saved
        write_certificate(located, verdict, folder / "random.cert.json")
        original = checker_module.load_plan
        checker_module.load_plan = lambda path: located  # the files are stand-ins for the in-memory plan
        try:
            result = check_certificate(str(folder / "random.cert.json"))
        finally:
            checker_module.load_plan = original
        assert result.ok, result.message
