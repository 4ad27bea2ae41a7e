"""Issue 14: the gate judges a design by its mission, names mean one thing, actuator use.

Points 1 (mission criterion by default, PASS impossible when a simulation failed), 3 (γ is
the unscaled closed loop's H∞ norm, μ peak the certified bound, gated separately),
4 (``magrobust design`` exits 1 on a failed gate) and 6 (energy to the end, saturation duty).
The truth values are the definitions stated in magrobust.recipes.schema.SimulationGate and
magrobust.sim.result.SimulationResult, checked on summaries built here and on real runs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from magrobust.cli import main
from magrobust.pipeline.gate import evaluate_gate, gate_needs_simulation
from magrobust.recipes import load_recipe
from magrobust.recipes.schema import Gate

DESIGNS = Path(__file__).resolve().parents[1] / "designs"
CHEN_SIMULATED = ("chen2009_mu", "chen2009_quasi_pd", "chen2009_classical_pd")


def _sim(
    *,
    recovery=30000.0,
    held_from=25000.0,
    end=35000.0,
    attitude=(1.0, -2.0, 3.0),
    box=20.0,
    duty=(0.1, 0.4, 0.1),
    energy=7e5,
    energy_total=7.2e5,
):
    return {
        "scenario": "storm",
        "seed": 2009,
        "recovery_time_s": recovery,
        "energy": energy,
        "energy_to_recovery": energy,
        "energy_total": energy_total,
        "saturation_duty": list(duty),
        "terminal_attitude_error_deg": list(attitude),
        "terminal_rate_error_deg_s": [0.001, 0.002, 0.003],
        "duration_s": end,
        "attitude_box": {
            "box_deg": box,
            "held_from_s": held_from,
            "held_for_s": 0.0 if held_from is None else end - held_from,
            "end_s": end,
        },
        "recovery_criterion": {
            "pitch_axis_tolerance_deg": 10.0,
            "rate_tolerance_deg_s": 0.05,
            "min_dwell_s": 600.0,
        },
    }


def _summary(*simulations, method="pd", **synthesis):
    return {
        "synthesis": {"method": method, "gamma": None, "mu_peak": None, **synthesis},
        "simulations": list(simulations),
    }


# -- point 1: the mission criterion ---------------------------------------------------------


def test_default_gate_passes_a_recovered_run_inside_the_box():
    verdict = evaluate_gate(Gate(), _summary(_sim()), has_validation=True)
    assert verdict.passed
    (judged,) = verdict.simulations
    assert judged.met and judged.text.startswith("criterion MET")
    assert "recovered at 30000 s" in judged.text
    assert "(1, -2, 3)°" in judged.text  # the terminal errors are in the sentence


def test_recovered_pitch_axis_but_pitch_angle_52_deg_off_fails():
    # the flagship's storm run of issue 14: pitch axis recovered, pitch angle 52.46° off
    summary = _summary(_sim(held_from=None, attitude=(-0.08, 52.46, -0.27)))
    verdict = evaluate_gate(Gate(), summary, has_validation=True)
    assert not verdict.passed
    (judged,) = verdict.simulations
    assert not judged.met and judged.text.startswith("criterion NOT MET")
    assert "outside the ±20° box (pitch 52.46°)" in judged.text
    assert "held: recovered at 30000 s" in judged.text
    assert any("outside the ±20° box" in reason for reason in verdict.reasons)


def test_box_entered_too_late_fails_the_dwell():
    # "staying": the final stay inside the box must last the dwell (default 600 s)
    summary = _summary(_sim(held_from=34700.0))
    verdict = evaluate_gate(Gate(), summary, has_validation=True)
    assert not verdict.passed
    assert "only 300 s before the end (needs 600 s)" in verdict.reasons[0]
    longer = Gate(simulations={"attitude_box_dwell_s": 200.0})
    assert evaluate_gate(longer, summary, has_validation=True).passed


def test_not_recovered_fails():
    verdict = evaluate_gate(Gate(), _summary(_sim(recovery=None)), has_validation=True)
    assert verdict.reasons == ("simulations.storm[seed 2009]: the attitude did not recover",)


def test_recipe_bounds_replace_the_defaults():
    summary = _summary(_sim(held_from=None, attitude=(0.0, 25.0, 0.0)))
    assert not evaluate_gate(Gate(), summary, has_validation=True).passed
    no_box = Gate(simulations={"attitude_box_deg": None})
    assert evaluate_gate(no_box, summary, has_validation=True).passed
    # a wider box than the one the summary measured cannot be judged: a failure, not a pass
    wider = Gate(simulations={"attitude_box_deg": 30.0})
    reasons = evaluate_gate(wider, summary, has_validation=True).reasons
    assert reasons == (
        "simulations.storm[seed 2009].attitude_box is not available (the ±30° stay was not "
        "measured)",
    )


def test_no_validation_section_no_mission_criterion():
    assert evaluate_gate(Gate(), _summary(), has_validation=False).passed
    # a recipe with validation whose simulations are missing cannot pass
    assert not evaluate_gate(Gate(), _summary(), has_validation=True).passed


simulation_entries = st.builds(
    _sim,
    recovery=st.one_of(st.none(), st.floats(0, 35000)),
    held_from=st.one_of(st.none(), st.floats(0, 35000)),
    attitude=st.tuples(*[st.floats(-180, 180)] * 3),
)


@settings(max_examples=200, derandomize=True, deadline=None)
@given(st.lists(simulation_entries, min_size=1, max_size=4))
def test_pass_is_impossible_when_a_simulation_failed(simulations):
    verdict = evaluate_gate(Gate(), _summary(*simulations), has_validation=True)
    assert len(verdict.simulations) == len(simulations)
    for entry, judged in zip(simulations, verdict.simulations, strict=True):
        box = entry["attitude_box"]
        expected = entry["recovery_time_s"] is not None and box["held_for_s"] >= 600.0
        assert judged.met == expected
        assert judged.text.startswith("criterion MET" if expected else "criterion NOT MET")
    assert verdict.passed == all(judged.met for judged in verdict.simulations)


@pytest.mark.parametrize("name", CHEN_SIMULATED)
def test_shipped_chen_recipes_gate_their_simulations(name):
    recipe = load_recipe(DESIGNS / f"{name}.yaml").recipe
    assert recipe.validation is not None and gate_needs_simulation(recipe.gate)
    spec = recipe.gate.simulations
    assert spec.require_recovery and spec.attitude_box_deg == 20.0


# -- point 3: γ and μ are different numbers, gated separately --------------------------------


def test_musyn_default_gates_mu_not_the_unscaled_gamma():
    summary = _summary(method="musyn", gamma=1.7243, mu_peak=0.88973)
    verdict = evaluate_gate(Gate(), summary)
    assert verdict.passed
    assert [c.metric for c in verdict.checks] == ["synthesis.mu_peak"]
    explicit = evaluate_gate(Gate(gamma_max=1.0), summary)
    assert not explicit.passed
    gamma_check = next(c for c in explicit.checks if c.metric == "synthesis.gamma")
    assert gamma_check.value == 1.7243 and not gamma_check.passed


def test_hinf_mu_peak_max_is_judged_on_the_certified_bound():
    summary = _summary(method="hinf", gamma=0.8891, mu_peak=0.8891)
    verdict = evaluate_gate(Gate(mu_peak_max=1.0), summary)
    assert verdict.passed
    assert {c.metric for c in verdict.checks} == {"synthesis.gamma", "synthesis.mu_peak"}


def test_classical_design_explicit_gamma_bound_says_why_it_is_missing():
    verdict = evaluate_gate(Gate(gamma_max=1.0), _summary())
    assert verdict.reasons == ("synthesis.gamma is not available (pd: no generalized plant)",)


def test_musyn_gamma_is_the_unscaled_closed_loop_norm():
    from magrobust.lti.norms import hinfnorm
    from magrobust.pipeline.run import run_design

    run = run_design(DESIGNS / "chen2009_mu.yaml", quick=True, progress=False, simulate=False)
    result = run.synthesis.result
    unscaled = hinfnorm(result.closed_loop)[0]
    scaled = hinfnorm(result.scaled_closed_loop)[0]
    synthesis = run.summary["synthesis"]
    assert synthesis["gamma"] == pytest.approx(unscaled, rel=1e-9)
    assert synthesis["mu_peak"] == pytest.approx(result.mu_peak, rel=1e-9)
    # they are two numbers: the unscaled norm of the flagship is well above its μ bound
    assert abs(unscaled - scaled) > 0.1 and synthesis["gamma"] != synthesis["mu_peak"]


def test_hinf_recipe_with_mu_peak_max_gets_a_certified_mu(tmp_path):
    from magrobust.lti.norms import hinfnorm
    from magrobust.pipeline.run import run_design

    text = (DESIGNS / "chen2009_mu.yaml").read_text()
    text = text.replace("method: musyn", "method: hinf").replace(
        "    max_iter: 20\n    rel_tol: 1.0e-3\n", "    rel_tol: 1.0e-3\n"
    )
    text = text.replace("  gamma_max: null\n", "  gamma_max: 2.0\n")
    text = text.split("\nvalidation:")[0] + "\nreport: {formats: []}\n"
    text = text.replace("  - key: validation", "  - topic: validation")
    path = tmp_path / "hinf.yaml"
    path.write_text(text)
    run = run_design(path, progress=False)
    synthesis = run.summary["synthesis"]
    gamma = hinfnorm(run.synthesis.result.closed_loop)[0]
    assert synthesis["gamma"] == pytest.approx(gamma, rel=1e-6)
    # μ ≤ σ̄ ≤ ‖M‖∞: the unscaled norm is a certified μ bound (scaling D = I)
    assert synthesis["mu_peak"] == synthesis["gamma"]
    assert "D = I" in synthesis["mu_peak_certificate"]
    assert synthesis["mu_lower_peak"] <= synthesis["mu_peak"]
    assert not any("not available" in reason for reason in run.gate.reasons)


# -- point 6: actuator use over the whole scenario -------------------------------------------


class _Saturating:
    """Commands 3× the torquer limit on x, half of it on y, nothing on z (a test stub)."""

    name = "saturating"

    def step(self, measurements):
        from magrobust.sim.fsw import Command

        return Command(np.array([30.0, 5.0, 0.0]), 0.0)


def test_saturation_duty_and_energy_to_the_end_on_a_real_run():
    from magrobust.sim import chen2009_storm_scenario, simulate

    scenario = chen2009_storm_scenario(duration_s=60.0, perturbations=("J2",))
    result = simulate(scenario, _Saturating())
    # the kernel clips x at ±10 A m² on every driven (even) tick; y (5 A m²) never reaches it
    assert result.saturation_duty == (1.0, 0.0, 0.0)
    assert result.max_dipole_A_m2 == 10.0
    # J = ½ Σ |m|² Ts over the driven ticks (half of the 600): ½ (10² + 5²) 0.1 · 300
    assert result.energy_total == pytest.approx(0.5 * (100 + 25) * 0.1 * 300, rel=1e-12)
    entry = result.summary()
    assert entry["energy_to_recovery"] == entry["energy"] == result.energy
    assert entry["energy_total"] == result.energy_total
    assert entry["saturation_duty"] == [1.0, 0.0, 0.0]


def test_saturation_and_energy_bounds_in_the_gate():
    gate = Gate(simulations={"saturation_duty_max": 0.3, "energy_total_max": 7.1e5})
    verdict = evaluate_gate(gate, _summary(_sim()), has_validation=True)
    assert not verdict.passed
    assert {reason.split(" = ")[0] for reason in verdict.reasons} == {
        "simulations.storm[seed 2009].energy_total",
        "simulations.storm[seed 2009].saturation_duty (largest axis)",
    }


# -- point 4: magrobust design exits 1 on a failed gate --------------------------------------


def _pid_recipe(tmp_path: Path, gate_line: str) -> Path:
    text = (DESIGNS / "cubesat_pid.yaml").read_text()
    old = "  overshoot_percent_max: 5.0\n"
    assert old in text
    text = text.replace(old, gate_line)
    text = text.replace("report:\n", "report:\n  formats: []\n")
    path = tmp_path / "pid.yaml"
    path.write_text(text)
    return path


def test_design_exit_codes(tmp_path, capsys):
    passing = _pid_recipe(tmp_path, "  overshoot_percent_max: 5.0\n")
    assert main(["design", str(passing), "--out", str(tmp_path / "a"), "--no-progress"]) == 0
    failing = _pid_recipe(tmp_path, "  overshoot_percent_max: 0.5\n")
    assert main(["design", str(failing), "--out", str(tmp_path / "b"), "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "FAILED: step_info.Overshoot" in out
    bad = _pid_recipe(tmp_path, "  overshoot_percent_max: -1\n")
    assert main(["design", str(bad), "--out", str(tmp_path / "c"), "--no-progress"]) == 2


def test_quasi_pd_recipe_meets_its_mission_in_the_full_storm():
    """The shipped quasi-PD recipe at its stated σ = 0.045, the whole 35,000 s scenario."""
    from magrobust.pipeline.run import run_design

    run = run_design(DESIGNS / "chen2009_quasi_pd.yaml", progress=False)
    (entry,) = run.summary["simulations"]
    (result,) = run.simulations
    # the verdict follows the measured run: recovered, and inside ±20° for the final 600 s
    euler = result.euler_BO_deg
    t = result.t_s
    final = t >= t[-1] - 600.0
    assert entry["recovery_time_s"] is not None
    assert np.all(np.abs(euler[final]) <= 20.0)
    assert entry["verdict"]["met"] and run.gate.passed
    assert math.isclose(entry["attitude_box"]["end_s"], 35000.0, abs_tol=0.5)
