"""Every shipped design runs end to end in quick mode (shortened storm scenario)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from magrobust.pipeline.run import run_design
from magrobust.recipes import load_recipe

DESIGNS = Path(__file__).resolve().parents[1] / "designs"
SIMULATED = ["chen2009_mu", "chen2009_quasi_pd", "chen2009_classical_pd"]


@pytest.mark.parametrize("name", SIMULATED)
def test_storm_scenario_runs_quickly(name):
    loaded = load_recipe(DESIGNS / f"{name}.yaml")
    run = run_design(loaded, quick=True, progress=False)
    assert len(run.simulations) == 1  # quick: one seed
    result = run.simulations[0]
    # quick mode cuts the scenario to the recipe's quick.duration_s (600 s) of 0.1 s ticks
    assert result.t_s[-1] == pytest.approx(loaded.recipe.quick.duration_s, abs=1.0)
    entry = run.summary["simulations"][0]
    assert entry["scenario"] == "storm" and entry["seed"] == 2009
    assert math.isfinite(entry["energy"]) and entry["energy"] >= 0
    assert len(entry["terminal_attitude_error_deg"]) == 3
    # issue 14: the 600 s quick run cannot meet the mission criterion, and the gate says so
    assert not run.gate.passed and not entry["verdict"]["met"]
    assert "quick run: the scenario cut to 600 s" in entry["verdict"]["text"]


@pytest.mark.parametrize("name", ["cubesat_pid", "sp_distillation_musyn"])
def test_synthesis_only_designs_have_no_validation(name):
    assert load_recipe(DESIGNS / f"{name}.yaml").recipe.validation is None
