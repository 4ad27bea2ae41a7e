"""The CI gate's checks and verdict sentences, whole: every field of every GateCheck and
SimulationVerdict the gate can produce, on hand-made summaries.

What the expected values rest on:

* the relations and what "not available" means: magrobust/pipeline/gate.py's module
  docstring and magrobust/recipes/schema.py (classes Gate and SimulationGate: γ, μ and the
  discrete μ strictly below; the step response and simulation bounds at most; the margins
  at least; a bound the recipe sets on a missing number fails);
* the message formats of magrobust/pipeline/design_run.py (GateCheck: "the metric, its
  value, the bound and by how much it is missed or met"; SimulationVerdict: "criterion MET:
  …" or "criterion NOT MET: …" with what held or failed and the terminal errors) with the
  digits of magrobust/pipeline/display.py (DIGITS = 5 significant digits for the numbers a
  person reads, 6 in a check's own "value relation bound" line);
* the numbers are chosen so that each expected text can be worked out by hand: e.g. 2.5
  against a bound 2 is 0.5 (25.0 %) above it.

tests/test_gate.py covers each bound at, inside and outside its value; this file pins what
the gate says, so that a message, a metric name or a check's order cannot change unnoticed
(the CLI, the report and summary.json all show these lines).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from magrobust.pipeline import gate as gate_module
from magrobust.pipeline.design_run import GateCheck, SimulationVerdict
from magrobust.pipeline.gate import evaluate_gate, simulation_label
from magrobust.recipes.schema import Gate, SimulationGate

LABEL = "simulations.storm[seed 2009]"
RECOVERY_WORDS = (
    "recovered (pitch axis y_B within 10° of y_O, the negative orbit normal, and |ω_BO| below "
    "0.05°/s, held to the end for at least 600 s)"
)
BOX_WORDS = (
    "roll, pitch and yaw of B from O inside ±20° at the end and staying there for at least "
    "the final 600 s"
)
TERMINAL_WORDS = "terminal attitude error (roll, pitch, yaw) (1, -2, 3)°, rate (0.001, 0.002, 0)°/s"


def _sim(**changes):
    """A recovered run: recovery at 30,000 s of 35,000 s, inside ±20° from 25,000 s."""
    simulation = {
        "scenario": "storm",
        "seed": 2009,
        "duration_s": 35000.0,
        "recovery_time_s": 30000.0,
        "energy": 7e5,
        "energy_total": 7.5e5,
        "saturation_duty": [0.1, 0.4, 0.2],
        "terminal_attitude_error_deg": [1.0, -2.0, 3.0],
        "terminal_rate_error_deg_s": [0.001, 0.002, 0.0],
        "attitude_box": {"box_deg": 20.0, "held_from_s": 25000.0, "held_for_s": 10000.0},
        "recovery_criterion": {
            "pitch_axis_tolerance_deg": 10.0,
            "rate_tolerance_deg_s": 0.05,
            "min_dwell_s": 600.0,
        },
    }
    simulation.update(changes)
    return simulation


def _summary(*simulations, method="musyn", **sections):
    return {
        "synthesis": {"method": method, "gamma": 1.5, "mu_peak": 0.9},
        "simulations": list(simulations),
        **sections,
    }


# -- one bound: _check ------------------------------------------------------------------


@pytest.mark.parametrize(
    "value, bound, relation, passed, message",
    [
        (1.5, 2.0, "<", True, "m = 1.5 < 2"),
        (2.0, 2.0, "<", False, "m = 2 is 0 (0.0%) above the bound 2"),
        (2.0, 2.0, "<=", True, "m = 2 <= 2"),
        (2.5, 2.0, "<=", False, "m = 2.5 is 0.5 (25.0%) above the bound 2"),
        (3.0, 2.0, ">=", True, "m = 3 >= 2"),
        (2.0, 2.0, ">=", True, "m = 2 >= 2"),
        (1.5, 2.0, ">=", False, "m = 1.5 is 0.5 (25.0%) below the bound 2"),
        # a negative bound: the share is of its size, |−1| / |−2|
        (-3.0, -2.0, ">=", False, "m = -3 is 1 (50.0%) below the bound -2"),
        (-1.0, -2.0, "<", False, "m = -1 is 1 (50.0%) above the bound -2"),
        # a zero bound has no share
        (0.25, 0.0, "<", False, "m = 0.25 is 0.25 above the bound 0"),
        # six significant digits in the check's own line, three in the excess
        (1.23456789, 1.0, "<", False, "m = 1.23457 is 0.235 (23.5%) above the bound 1"),
        (math.inf, 6.0, ">=", True, "m = inf >= 6"),
    ],
)
def test_check_line(value, bound, relation, passed, message):
    check = gate_module._check("m", value, bound, relation)
    assert check == GateCheck("m", value, bound, relation, passed, message)


def test_check_value_is_a_float():
    check = gate_module._check("m", np.int64(3), 2.0, ">=")
    assert type(check.value) is float and check.value == 3.0


@pytest.mark.parametrize("value", [None, math.nan, np.float64("nan")])
def test_missing_value_fails_with_its_reason(value):
    plain = gate_module._check("m", value, 2.0, "<")
    assert plain == GateCheck("m", None, 2.0, "<", False, "m is not available")
    why = gate_module._check("m", value, 2.0, ">=", reason="no crossover")
    assert why == GateCheck("m", None, 2.0, ">=", False, "m is not available (no crossover)")


# -- the design bounds of evaluate_gate --------------------------------------------------


def test_every_design_bound_in_order_with_its_metric_and_relation():
    gate = Gate(
        gamma_max=2.0,
        mu_peak_max=1.0,
        discrete_mu_peak_max=1.0,
        gain_margin_min=2.0,
        phase_margin_deg_min=30.0,
        disk_margin_min=0.5,
        overshoot_percent_max=10.0,
        settling_time_s_max=100.0,
        simulations={"require_recovery": False, "attitude_box_deg": None},
    )
    summary = _summary(
        discretization={"mu_peak_discrete": 0.95},
        margins={
            "gain_margin": 4.0,
            "phase_margin_deg": 60.0,
            "disk_margin": 0.75,
            "gain_crossover": True,
        },
        step_info={"Overshoot": 5.0, "SettlingTime": 80.0},
    )
    verdict = evaluate_gate(gate, summary, has_validation=False)
    assert verdict.passed and verdict.reasons == () and verdict.simulations == ()
    assert verdict.checks == (
        GateCheck("synthesis.gamma", 1.5, 2.0, "<", True, "synthesis.gamma = 1.5 < 2"),
        GateCheck("synthesis.mu_peak", 0.9, 1.0, "<", True, "synthesis.mu_peak = 0.9 < 1"),
        GateCheck(
            "discretization.mu_peak_discrete",
            0.95,
            1.0,
            "<",
            True,
            "discretization.mu_peak_discrete = 0.95 < 1",
        ),
        GateCheck("margins.gain_margin", 4.0, 2.0, ">=", True, "margins.gain_margin = 4 >= 2"),
        GateCheck(
            "margins.phase_margin_deg",
            60.0,
            30.0,
            ">=",
            True,
            "margins.phase_margin_deg = 60 >= 30",
        ),
        GateCheck(
            "margins.disk_margin", 0.75, 0.5, ">=", True, "margins.disk_margin = 0.75 >= 0.5"
        ),
        GateCheck("step_info.Overshoot", 5.0, 10.0, "<=", True, "step_info.Overshoot = 5 <= 10"),
        GateCheck(
            "step_info.SettlingTime",
            80.0,
            100.0,
            "<=",
            True,
            "step_info.SettlingTime = 80 <= 100",
        ),
    )


def test_failed_bounds_give_the_reasons_in_order():
    gate = Gate(gamma_max=1.0, overshoot_percent_max=10.0, settling_time_s_max=100.0)
    summary = _summary(step_info={"Overshoot": 12.5, "SettlingTime": 80.0})
    verdict = evaluate_gate(gate, summary, has_validation=False)
    assert not verdict.passed
    assert verdict.reasons == (
        "synthesis.gamma = 1.5 is 0.5 (50.0%) above the bound 1",
        "step_info.Overshoot = 12.5 is 2.5 (25.0%) above the bound 10",
    )
    # γ (explicit), μ (the D-K default), overshoot, settling time
    assert [c.passed for c in verdict.checks] == [False, True, False, True]


def test_sections_written_as_null_count_as_missing_numbers():
    gate = Gate(discrete_mu_peak_max=1.0, disk_margin_min=0.5, overshoot_percent_max=5.0)
    summary = {
        "synthesis": None,
        "discretization": None,
        "margins": None,
        "step_info": None,
        "simulations": None,
    }
    verdict = evaluate_gate(gate, summary)
    # no method: neither γ nor μ applies by default; the three explicit bounds fail
    assert verdict.reasons == (
        "discretization.mu_peak_discrete is not available",
        "margins.disk_margin is not available",
        "step_info.Overshoot is not available",
    )
    assert verdict.simulations == ()


@pytest.mark.parametrize("method", ["pd", "quasi_pd", "pid"])
def test_classical_method_says_why_gamma_and_mu_are_missing(method):
    summary = {"synthesis": {"method": method, "gamma": None, "mu_peak": None}}
    assert evaluate_gate(Gate(), summary).checks == ()
    verdict = evaluate_gate(Gate(gamma_max=1.0, mu_peak_max=1.0), summary)
    why = f"{method}: no generalized plant"
    assert verdict.reasons == (
        f"synthesis.gamma is not available ({why})",
        f"synthesis.mu_peak is not available ({why})",
    )


def test_hinf_design_without_mu_says_there_is_no_block_structure():
    summary = {"synthesis": {"method": "hinf", "gamma": 0.8, "mu_peak": None}}
    verdict = evaluate_gate(Gate(mu_peak_max=1.0), summary)
    assert verdict.reasons == (
        "synthesis.mu_peak is not available (no uncertainty block structure)",
    )
    # by default an H∞ design is gated on γ only, a D-K design on μ only
    assert [c.metric for c in evaluate_gate(Gate(), summary).checks] == ["synthesis.gamma"]
    musyn = {"synthesis": {"method": "musyn", "gamma": 1.8, "mu_peak": 0.7}}
    assert [c.metric for c in evaluate_gate(Gate(), musyn).checks] == ["synthesis.mu_peak"]
    # a bound set explicitly to null is not checked
    assert evaluate_gate(Gate(mu_peak_max=None), musyn).checks == ()


def test_an_explicit_gamma_bound_gates_a_musyn_design():
    musyn = {"synthesis": {"method": "musyn", "gamma": 1.8, "mu_peak": 0.7}}
    verdict = evaluate_gate(Gate(gamma_max=2.0), musyn)
    assert [(c.metric, c.passed) for c in verdict.checks] == [
        ("synthesis.gamma", True),
        ("synthesis.mu_peak", True),
    ]


def test_infinite_margins_written_as_null():
    gate = Gate(gain_margin_min=6.0, phase_margin_deg_min=45.0)
    # summary.json writes an infinite gain margin as null, and a loop that never crosses
    # 0 dB has no phase margin (gain_crossover false): both are infinite, both pass
    summary = _summary(
        margins={"gain_margin": None, "phase_margin_deg": None, "gain_crossover": False}
    )
    checks = evaluate_gate(gate, summary, has_validation=False).checks[1:]  # after μ
    assert [(c.value, c.passed) for c in checks] == [(math.inf, True), (math.inf, True)]
    # a loop that crosses 0 dB must have its phase margin, and a gain margin key left out
    # entirely is missing, not infinite
    summary = _summary(margins={"phase_margin_deg": None, "gain_crossover": True})
    verdict = evaluate_gate(gate, summary, has_validation=False)
    assert verdict.reasons == (
        "margins.gain_margin is not available",
        "margins.phase_margin_deg is not available",
    )


# -- the mission criterion: labels and words --------------------------------------------


def test_simulation_label():
    assert simulation_label({"scenario": "storm", "seed": 2009}) == LABEL
    assert simulation_label({"scenario": "storm", "seed": 0}) == "simulations.storm[seed 0]"
    assert simulation_label({"scenario": "storm"}) == "simulations.storm"
    assert simulation_label({"scenario": "storm", "seed": None}) == "simulations.storm"


def test_criterion_in_words_with_every_bound():
    spec = SimulationGate(
        recovery_time_s_max=30000.0,
        energy_max=7e5,
        energy_total_max=8e5,
        saturation_duty_max=0.5,
        terminal_attitude_error_deg_max=5.0,
        terminal_rate_error_deg_s_max=0.01,
    )
    assert gate_module._criterion_words(spec, _sim()) == (
        f"{RECOVERY_WORDS} and {BOX_WORDS} and recovery time ≤ 30000 s and energy to recovery "
        "≤ 7e+05 A² m² s and energy to the end ≤ 8e+05 A² m² s and each torquer at its limit "
        "on at most 0.5 of its ticks and terminal attitude error ≤ 5° per axis and terminal "
        "rate error ≤ 0.01°/s per axis"
    )


def test_criterion_in_words_without_the_scenarios_recovery_numbers_or_any_bound():
    spec = SimulationGate(attitude_box_deg=15.0, attitude_box_dwell_s=900.0)
    words = gate_module._criterion_words(spec, _sim(recovery_criterion=None))
    assert words == (
        "recovered (the scenario's recovery criterion, held to the end) and roll, pitch and "
        "yaw of B from O inside ±15° at the end and staying there for at least the final 900 s"
    )
    nothing = SimulationGate(require_recovery=False, attitude_box_deg=None)
    assert gate_module._criterion_words(nothing, _sim()) == "no criterion"


# -- the attitude box ---------------------------------------------------------------------


def _box_check(box, **changes):
    return gate_module._box_check(SimulationGate(), LABEL, _sim(attitude_box=box, **changes))


def test_box_inside_for_the_dwell_passes():
    check = _box_check({"box_deg": 20.0, "held_from_s": 25000.0, "held_for_s": 10000.0})
    message = f"{LABEL}: inside ±20° from 25000 s to the end (10000 s ≥ 600 s)"
    assert check == GateCheck(f"{LABEL}.attitude_box", 10000.0, 600.0, ">=", True, message)
    # exactly the dwell is enough ("for at least", schema)
    check = _box_check({"box_deg": 20.0, "held_from_s": 34400.0, "held_for_s": 600.0})
    assert check.passed


def test_box_entered_too_late_fails_with_the_time_held():
    check = _box_check({"box_deg": 20.0, "held_from_s": 34500.0, "held_for_s": 500.0})
    message = (
        f"{LABEL}: the attitude entered the ±20° box for good only 500 s before the end "
        "(needs 600 s)"
    )
    assert check == GateCheck(f"{LABEL}.attitude_box", 500.0, 600.0, ">=", False, message)
    # a stay of unknown length counts as none
    check = _box_check({"box_deg": 20.0, "held_from_s": 34500.0, "held_for_s": None})
    assert (check.value, check.passed) == (0.0, False)
    assert "for good only 0 s before the end" in check.message


def test_box_never_entered_names_the_worst_angle():
    box = {"box_deg": 20.0, "held_from_s": None, "held_for_s": 0.0}
    check = _box_check(box, terminal_attitude_error_deg=[1.0, -30.5, 25.0])
    message = f"{LABEL}: the attitude ends outside the ±20° box (pitch -30.5°)"
    assert check == GateCheck(f"{LABEL}.attitude_box", 0.0, 600.0, ">=", False, message)
    check = _box_check(box, terminal_attitude_error_deg=[40.0, -30.5, 25.0])
    assert check.message.endswith("box (roll 40°)")
    check = _box_check(box, terminal_attitude_error_deg=[1.0, 2.0, -179.0])
    assert check.message.endswith("box (yaw -179°)")
    for missing in (None, []):
        check = _box_check(box, terminal_attitude_error_deg=missing)
        assert check.message == f"{LABEL}: the attitude ends outside the ±20° box"


@pytest.mark.parametrize("box", [None, {}, {"box_deg": 10.0, "held_from_s": 0.0}])
def test_box_not_measured_for_this_half_width_is_missing(box):
    check = _box_check(box)
    message = f"{LABEL}.attitude_box is not available (the ±20° stay was not measured)"
    assert check == GateCheck(f"{LABEL}.attitude_box", None, 20.0, "<=", False, message)


# -- one simulation, every bound ------------------------------------------------------------


def _all_bounds():
    return SimulationGate(
        recovery_time_s_max=30000.0,
        energy_max=8e5,
        energy_total_max=7e5,
        saturation_duty_max=0.5,
        terminal_attitude_error_deg_max=2.5,
        terminal_rate_error_deg_s_max=0.01,
    )


def test_every_simulation_check_in_order():
    checks = gate_module._one_simulation(_all_bounds(), _sim())
    assert checks == [
        GateCheck(
            f"{LABEL}.recovery_time_s",
            30000.0,
            35000.0,
            "<",
            True,
            f"{LABEL}: recovered at 30000 s",
        ),
        GateCheck(
            f"{LABEL}.recovery_time_s",
            30000.0,
            30000.0,
            "<=",
            True,
            f"{LABEL}.recovery_time_s = 30000 <= 30000",
        ),
        GateCheck(f"{LABEL}.energy", 7e5, 8e5, "<=", True, f"{LABEL}.energy = 700000 <= 800000"),
        GateCheck(
            f"{LABEL}.energy_total",
            7.5e5,
            7e5,
            "<=",
            False,
            f"{LABEL}.energy_total = 750000 is 5e+04 (7.1%) above the bound 700000",
        ),
        GateCheck(
            f"{LABEL}.saturation_duty (largest axis)",
            0.4,
            0.5,
            "<=",
            True,
            f"{LABEL}.saturation_duty (largest axis) = 0.4 <= 0.5",
        ),
        GateCheck(
            f"{LABEL}.terminal_attitude_error_deg (largest component)",
            3.0,
            2.5,
            "<=",
            False,
            f"{LABEL}.terminal_attitude_error_deg (largest component) = 3 is 0.5 (20.0%) above "
            "the bound 2.5",
        ),
        GateCheck(
            f"{LABEL}.terminal_rate_error_deg_s (largest component)",
            0.002,
            0.01,
            "<=",
            True,
            f"{LABEL}.terminal_rate_error_deg_s (largest component) = 0.002 <= 0.01",
        ),
        GateCheck(
            f"{LABEL}.attitude_box",
            10000.0,
            600.0,
            ">=",
            True,
            f"{LABEL}: inside ±20° from 25000 s to the end (10000 s ≥ 600 s)",
        ),
    ]


def test_a_run_that_did_not_recover_or_lost_its_numbers():
    simulation = _sim(
        recovery_time_s=None,
        duration_s=None,
        energy=None,
        energy_total=math.nan,
        saturation_duty=[],
        terminal_attitude_error_deg=None,
        terminal_rate_error_deg_s=[],
    )
    checks = gate_module._one_simulation(_all_bounds(), simulation)
    # no duration: "before the end of the run" is then any finite time
    assert checks[0] == GateCheck(
        f"{LABEL}.recovery_time_s",
        None,
        math.inf,
        "<",
        False,
        f"{LABEL}: the attitude did not recover",
    )
    assert [c.message for c in checks[1:7]] == [
        f"{LABEL}.recovery_time_s is not available",
        f"{LABEL}.energy is not available",
        f"{LABEL}.energy_total is not available",
        f"{LABEL}.saturation_duty (largest axis) is not available",
        f"{LABEL}.terminal_attitude_error_deg (largest component) is not available",
        f"{LABEL}.terminal_rate_error_deg_s (largest component) is not available",
    ]
    assert not any(c.passed for c in checks[:7]) and checks[7].passed


def test_recovery_only_when_required():
    spec = SimulationGate(require_recovery=False, attitude_box_deg=None, energy_max=1e6)
    (check,) = gate_module._one_simulation(spec, _sim(recovery_time_s=None))
    assert check.metric == f"{LABEL}.energy" and check.passed


def test_largest_terminal_error_counts_whatever_its_sign():
    spec = SimulationGate(
        require_recovery=False,
        attitude_box_deg=None,
        terminal_attitude_error_deg_max=2.5,
        terminal_rate_error_deg_s_max=0.01,
    )
    simulation = _sim(
        terminal_attitude_error_deg=[-4.0, 1.0, 3.0], terminal_rate_error_deg_s=[0.0, -0.02, 0.005]
    )
    attitude, rate = gate_module._one_simulation(spec, simulation)
    assert (attitude.value, attitude.passed) == (4.0, False)
    assert (rate.value, rate.passed) == (0.02, False)


# -- the verdict of each simulation, in words ---------------------------------------------


def test_met_verdict_sentence():
    verdict = evaluate_gate(Gate(), _summary(_sim()))
    assert verdict.passed and verdict.reasons == ()
    (simulation,) = verdict.simulations
    assert simulation == SimulationVerdict(
        label=LABEL,
        met=True,
        criterion=f"{RECOVERY_WORDS} and {BOX_WORDS}",
        text=(
            "criterion MET: recovered at 30000 s; inside ±20° from 25000 s to the end "
            f"(10000 s ≥ 600 s); {TERMINAL_WORDS}"
        ),
    )


def test_not_met_verdict_sentence_says_what_failed_then_what_held():
    run = _sim(recovery_time_s=None)
    verdict = evaluate_gate(Gate(), _summary(run))
    assert not verdict.passed
    assert verdict.reasons == (f"{LABEL}: the attitude did not recover",)
    (simulation,) = verdict.simulations
    assert not simulation.met
    assert simulation.text == (
        "criterion NOT MET: the attitude did not recover; held: inside ±20° from 25000 s to "
        f"the end (10000 s ≥ 600 s); {TERMINAL_WORDS}"
    )


def test_not_met_with_nothing_held_and_no_terminal_errors():
    run = _sim(
        recovery_time_s=None,
        attitude_box=None,
        terminal_attitude_error_deg=None,
        terminal_rate_error_deg_s=None,
    )
    (simulation,) = evaluate_gate(Gate(), _summary(run)).simulations
    assert simulation.text == (
        "criterion NOT MET: the attitude did not recover; simulations.storm[seed 2009]"
        ".attitude_box is not available (the ±20° stay was not measured); terminal attitude "
        "error (roll, pitch, yaw) n/a°, rate n/a°/s"
    )


def test_quick_verdict_says_the_scenario_was_cut():
    summary = dict(_summary(_sim(duration_s=600.0, recovery_time_s=None)), quick=True)
    (simulation,) = evaluate_gate(Gate(), summary).simulations
    assert simulation.text.startswith(
        "criterion NOT MET (quick run: the scenario cut to 600 s): the attitude did not recover"
    )
    summary = dict(_summary(_sim()), quick=True)
    (simulation,) = evaluate_gate(Gate(), summary).simulations
    assert simulation.text.startswith("criterion MET (quick run: the scenario cut to 35000 s): ")
    # no duration recorded: nothing to say about the cut
    summary = dict(_summary(_sim(duration_s=None)), quick=True)
    (simulation,) = evaluate_gate(Gate(), summary).simulations
    assert simulation.text.startswith("criterion MET: recovered at 30000 s")
    # a full run says nothing about quick mode
    (simulation,) = evaluate_gate(Gate(), _summary(_sim(duration_s=600.0))).simulations
    assert "quick" not in simulation.text


def test_each_simulation_gets_its_own_verdict():
    runs = [_sim(seed=1), _sim(seed=2, recovery_time_s=None), _sim(seed=3)]
    verdict = evaluate_gate(Gate(), _summary(*runs))
    assert [(v.label, v.met) for v in verdict.simulations] == [
        ("simulations.storm[seed 1]", True),
        ("simulations.storm[seed 2]", False),
        ("simulations.storm[seed 3]", True),
    ]
    assert len(verdict.checks) == 1 + 3 * 2 and not verdict.passed  # μ, then 2 per run
    assert verdict.reasons == ("simulations.storm[seed 2]: the attitude did not recover",)


# -- when the simulations are judged ------------------------------------------------------


def test_simulations_judged_by_default_only_with_a_validation_section():
    summary = _summary(_sim(recovery_time_s=None))
    # has_validation defaults to "the summary holds simulations"
    assert not evaluate_gate(Gate(), summary).passed
    assert evaluate_gate(Gate(), summary, has_validation=False).checks[1:] == ()
    # a validation section whose summary lost its simulations: not available, no verdicts
    verdict = evaluate_gate(Gate(), _summary(), has_validation=True)
    assert verdict.checks[1:] == (
        GateCheck("simulations", None, 0.0, "<", False, "simulations is not available"),
    )
    assert verdict.simulations == () and not verdict.passed
    # no validation section and no simulations: the default criterion does not apply
    assert evaluate_gate(Gate(), _summary()).passed


@pytest.mark.parametrize(
    "gate",
    [
        Gate(simulations=SimulationGate()),
        Gate(simulations={"energy_max": 1e9}),
        Gate(simulations={"require_recovery": True}),
    ],
)
def test_an_explicit_simulation_criterion_applies_without_a_validation_section(gate):
    verdict = evaluate_gate(gate, _summary(), has_validation=False)
    assert verdict.reasons == ("simulations is not available",)


def test_a_gate_that_names_no_simulation_metric_judges_no_simulation():
    gate = Gate(simulations={"require_recovery": False, "attitude_box_deg": None})
    verdict = evaluate_gate(gate, _summary(_sim(recovery_time_s=None)), has_validation=True)
    assert verdict.simulations == () and [c.metric for c in verdict.checks] == ["synthesis.mu_peak"]
