"""The CI gate's bounds, each on a summary just inside, at, and just outside the bound.

The expected verdicts follow the schema's documented relations (magrobust/recipes/schema.py,
class Gate and SimulationGate): γ, μ and the discrete μ strictly below their bounds; the
recovery time, energy and terminal errors at most their bounds; the margins at least theirs.
"""

from __future__ import annotations

import math

import pytest

from magrobust.pipeline.gate import evaluate_gate, gate_needs_simulation
from magrobust.recipes.schema import Gate


def _simulation(**metrics):
    base = {
        "scenario": "storm",
        "seed": 7,
        "recovery_time_s": 3000.0,
        "energy": 9.0e4,
        "terminal_attitude_error_deg": [1.0, -2.0, 0.5],
        "terminal_rate_error_deg_s": [0.001, -0.002, 0.0],
    }
    base.update(metrics)
    return base


def _summary(*, synthesis=None, simulations=(), **sections):
    return {
        "synthesis": {"method": "musyn", "gamma": 0.5, "mu_peak": 0.5, **(synthesis or {})},
        "simulations": list(simulations),
        **sections,
    }


def _only(verdict):
    (check,) = verdict.checks
    return check


@pytest.mark.parametrize(
    "bound, value, passed",
    [(3000.0, 2999.9, True), (3000.0, 3000.0, True), (3000.0, 3000.1, False)],
)
def test_recovery_time_bound(bound, value, passed):
    gate = Gate(gamma_max=None, mu_peak_max=None, simulations={"recovery_time_s_max": bound})
    verdict = evaluate_gate(gate, _summary(simulations=[_simulation(recovery_time_s=value)]))
    check = _only(verdict)
    assert (verdict.passed, check.passed) == (passed, passed)
    assert check.metric == "simulations.storm[seed 7].recovery_time_s"
    assert (check.value, check.bound, check.relation) == (value, bound, "<=")


def test_recovery_time_bound_fails_when_the_run_did_not_recover():
    gate = Gate(gamma_max=None, mu_peak_max=None, simulations={"recovery_time_s_max": 1e9})
    verdict = evaluate_gate(gate, _summary(simulations=[_simulation(recovery_time_s=None)]))
    assert not verdict.passed
    assert verdict.reasons == ("simulations.storm[seed 7].recovery_time_s is not available",)


def test_require_recovery():
    gate = Gate(gamma_max=None, mu_peak_max=None, simulations={"require_recovery": True})
    assert evaluate_gate(gate, _summary(simulations=[_simulation()])).passed
    verdict = evaluate_gate(gate, _summary(simulations=[_simulation(recovery_time_s=None)]))
    assert verdict.reasons == ("simulations.storm[seed 7]: the attitude did not recover",)


@pytest.mark.parametrize(
    "key, values, bound, passed",
    [
        # the largest component in absolute value counts, whatever its sign
        ("terminal_attitude_error_deg", [1.0, -10.0, 3.0], 10.0, True),
        ("terminal_attitude_error_deg", [1.0, -10.5, 3.0], 10.0, False),
        ("terminal_attitude_error_deg", [10.5, 1.0, 3.0], 10.0, False),
        ("terminal_rate_error_deg_s", [0.0, 0.0, -0.05], 0.05, True),
        ("terminal_rate_error_deg_s", [0.0, 0.0, -0.051], 0.05, False),
    ],
)
def test_terminal_error_bounds(key, values, bound, passed):
    gate = Gate(gamma_max=None, mu_peak_max=None, simulations={f"{key}_max": bound})
    verdict = evaluate_gate(gate, _summary(simulations=[_simulation(**{key: values})]))
    check = _only(verdict)
    assert check.passed == verdict.passed == passed
    assert check.value == max(abs(v) for v in values)
    assert check.metric == f"simulations.storm[seed 7].{key} (largest component)"


def test_every_simulation_is_checked_and_missing_simulations_fail():
    gate = Gate(gamma_max=None, mu_peak_max=None, simulations={"energy_max": 1e5})
    runs = [_simulation(seed=1), _simulation(seed=2, energy=2e5)]
    verdict = evaluate_gate(gate, _summary(simulations=runs))
    assert [c.passed for c in verdict.checks] == [True, False]
    assert verdict.reasons[0].startswith("simulations.storm[seed 2].energy = 200000 is 1e+05")
    assert gate_needs_simulation(gate)
    assert not evaluate_gate(gate, _summary()).passed  # no simulation: not available
    assert not gate_needs_simulation(Gate())


@pytest.mark.parametrize(
    "value, passed", [(0.99, True), (1.0, False), (1.01, False), (None, False)]
)
def test_discrete_mu_bound(value, passed):
    gate = Gate(gamma_max=None, mu_peak_max=None, discrete_mu_peak_max=1.0)
    summary = _summary(discretization={"mu_peak_discrete": value})
    check = _only(evaluate_gate(gate, summary))
    assert (check.metric, check.relation, check.passed) == (
        "discretization.mu_peak_discrete",
        "<",
        passed,
    )


def test_discrete_mu_bound_applies_only_when_set():
    summary = _summary(discretization={"mu_peak_discrete": 5.0})
    assert evaluate_gate(Gate(), summary).passed


@pytest.mark.parametrize(
    "key, metric, bound, inside, at, outside",
    [
        ("gain_margin_min", "gain_margin", 2.0, 2.5, 2.0, 1.9),
        ("phase_margin_deg_min", "phase_margin_deg", 45.0, 60.0, 45.0, 44.0),
        ("disk_margin_min", "disk_margin", 0.5, 0.8, 0.5, 0.49),
    ],
)
def test_margin_minimums(key, metric, bound, inside, at, outside):
    gate = Gate(gamma_max=None, mu_peak_max=None, **{key: bound})
    verdicts = [
        evaluate_gate(gate, _summary(margins={metric: value})) for value in (inside, at, outside)
    ]
    assert [v.passed for v in verdicts] == [True, True, False]
    check = _only(verdicts[2])
    assert (check.metric, check.relation) == (f"margins.{metric}", ">=")
    assert check.message.endswith(f"below the bound {bound:g}")
    assert not evaluate_gate(gate, _summary(margins={})).passed  # not available


def test_infinite_gain_margin_written_as_null_passes_a_minimum():
    gate = Gate(gamma_max=None, mu_peak_max=None, gain_margin_min=6.0)
    check = _only(evaluate_gate(gate, _summary(margins={"gain_margin": None})))
    assert check.passed and check.value == math.inf


@pytest.mark.parametrize(
    "key, metric, bound, values",
    [
        ("overshoot_percent_max", "Overshoot", 5.0, (4.0, 5.0, 5.1)),
        ("settling_time_s_max", "SettlingTime", 1.2, (1.0, 1.2, 1.3)),
    ],
)
def test_step_response_maximums(key, metric, bound, values):
    gate = Gate(gamma_max=None, mu_peak_max=None, **{key: bound})
    verdicts = [evaluate_gate(gate, _summary(step_info={metric: v})) for v in values]
    assert [v.passed for v in verdicts] == [True, True, False]


@pytest.mark.parametrize(
    "gamma, mu, reasons",
    [
        (0.99, 0.99, ()),
        (1.0, 0.5, ("synthesis.gamma = 1 is 0 (0.0%) above the bound 1",)),
        (0.5, 1.02, ("synthesis.mu_peak = 1.02 is 0.02 (2.0%) above the bound 1",)),
    ],
)
def test_gamma_and_mu_strictly_below_one_by_default(gamma, mu, reasons):
    verdict = evaluate_gate(Gate(), _summary(synthesis={"gamma": gamma, "mu_peak": mu}))
    assert verdict.reasons == reasons and verdict.passed == (not reasons)
    assert [c.metric for c in verdict.checks] == ["synthesis.gamma", "synthesis.mu_peak"]


def test_hinf_design_has_no_mu_by_default_but_an_explicit_mu_bound_needs_it():
    hinf = _summary(synthesis={"method": "hinf", "gamma": 0.9, "mu_peak": None})
    assert [c.metric for c in evaluate_gate(Gate(), hinf).checks] == ["synthesis.gamma"]
    assert evaluate_gate(Gate(mu_peak_max=1.0), hinf).reasons == (
        "synthesis.mu_peak is not available",
    )
    nan = _summary(synthesis={"gamma": math.nan})
    assert evaluate_gate(Gate(), nan).reasons == ("synthesis.gamma is not available",)
