"""The flagship flies: its own D-K controller brings the attitude into ±20° and keeps it there.

Issue 14, point 2. designs/chen2009_mu.yaml is synthesized by its own D-K iteration and flown
through the pipeline's validation stage (transform (31), feedback linearization, K(z) at
0.1 s, the recovery sequence) in the recipe's storm scenario, shortened so that the test
stays well under a minute: the wheel already spun up, a 60° pitch error and 10° on roll and
yaw with small rates, 8,000 s of storm. The full 35,000 s run from the recipe's tumble is
README.md's table (``python examples/chen2009_table1.py --own-mu``).

Beside it, examples/recipes/chen2009_mu_paper_weights.yaml (the paper's W2, whose K cancels
most of the transform's stiffness in flight) flown in the same run leaves the pitch angle
creeping several times further from zero: the flight behaviour its recipe states.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from magrobust.pipeline.run import run_design
from magrobust.sim.result import EULER_BOX_DEG

ROOT = Path(__file__).resolve().parents[1]
FLAGSHIP = ROOT / "designs" / "chen2009_mu.yaml"
PAPER_WEIGHTS = ROOT / "examples" / "recipes" / "chen2009_mu_paper_weights.yaml"
DURATION_S = 8000.0
#: How long the attitude must have stayed in the box at the end of the shortened run (s).
MIN_HELD_S = 3000.0

SHORTENED = (
    ("duration_s: 35000.0", f"duration_s: {DURATION_S}"),
    ("euler_BO_deg: [60.0, -50.0, 135.0]", "euler_BO_deg: [10.0, 60.0, -10.0]"),
    ("omega_BO_B_deg_s: [3.0, -4.0, 2.0]", "omega_BO_B_deg_s: [0.05, -0.05, 0.05]"),
    ("h_wheel_N_m_s: 0.0 ", "h_wheel_N_m_s: -0.4 "),
)


def _fly(recipe: Path, tmp_path: Path):
    text = recipe.read_text(encoding="utf-8")
    for old, new in SHORTENED:
        assert old in text, f"{recipe.name} no longer has {old!r}"
        text = text.replace(old, new)
    path = tmp_path / recipe.name
    path.write_text(text, encoding="utf-8")
    run = run_design(path, progress=False)
    (simulation,) = run.simulations
    return run, simulation


def _in_box_from(simulation) -> float | None:
    """Start of the final stretch with roll, pitch and yaw all within ±20° (None if not)."""
    t_s, euler = simulation.histories["t_s"], simulation.histories["euler_BO_deg"]
    inside = np.all(np.abs(euler) <= EULER_BOX_DEG, axis=1)
    if not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    return float(t_s[0 if outside.size == 0 else outside[-1] + 1])


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    folder = tmp_path_factory.mktemp("flagship_flies")
    return {"flagship": _fly(FLAGSHIP, folder), "paper_weights": _fly(PAPER_WEIGHTS, folder)}


@pytest.mark.slow
def test_flagship_controller_brings_the_attitude_into_the_box_and_keeps_it(flights):
    run, simulation = flights["flagship"]
    assert run.synthesis.mu_lower_peak <= run.synthesis.mu_peak < 1.0  # certified
    phases = [phase for _, phase in simulation.events]
    assert phases[-1] == "acquisition"
    entered = _in_box_from(simulation)
    assert entered is not None, simulation.terminal_attitude_error_deg
    assert DURATION_S - entered >= MIN_HELD_S, entered
    assert simulation.recovered  # the recipe's criterion: pitch axis and rates, held
    assert np.all(np.abs(simulation.terminal_attitude_error_deg) < EULER_BOX_DEG)


@pytest.mark.slow
def test_paper_weights_controller_leaves_the_pitch_angle_creeping(flights):
    # Same run, the paper's W2: μ < 1 is certified too, but the pitch angle stays several
    # times further off over the last 2,000 s (its K cancels most of a0 in flight).
    flagship, paper = flights["flagship"][1], flights["paper_weights"][1]
    assert flights["paper_weights"][0].synthesis.mu_peak < 1.0

    def pitch_over_last_2000_s(simulation):
        t_s, euler = simulation.histories["t_s"], simulation.histories["euler_BO_deg"]
        return np.abs(euler[t_s >= t_s[-1] - 2000.0, 1])

    assert pitch_over_last_2000_s(paper).min() > 3.0 * pitch_over_last_2000_s(flagship).max()
