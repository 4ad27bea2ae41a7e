"""Table I of Chen, Jing & Li (2009): the ordering of the three recovery controllers.

The paper's Table I (magnetic storm) orders recovery time and energy (eq. 35) as
μ-synthesis < quasi-PD < classical PD.  The full 35,000 s comparison is
``examples/chen2009_table1.py`` (``benchmarks/bench_table1.py`` times it); here a shortened
storm scenario starts where the detumbling leaves off (wheel at its bias, pitch axis 32° from
the negative orbit normal, no inertial transverse rate) and runs the same three controllers,
built by the example's own :func:`table_cases` with its choices, for 12,000 s.  A second
comparison runs the whole 35,000 s sequence from the first seeded random tumble at the
recipes' design bandwidth σ = 0.064 (the nutation frequency, see the recipes' assumption),
where the paper's time ordering does not reproduce (an xfail with the measured times).
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from magrobust.sim import kernel
from magrobust.sim.campaign import run_campaign
from magrobust.sim.fsw.feedback_linearization import CHEN2009_ORBIT_RATE_RAD_S
from magrobust.sim.scenario import InitialState, chen2009_storm_scenario, euler_321_to_quaternion

_PATH = Path(__file__).resolve().parents[1] / "examples" / "chen2009_table1.py"
_SPEC = importlib.util.spec_from_file_location("chen2009_table1", _PATH)
table1 = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(table1)


def _short_scenario():
    q_BO = euler_321_to_quaternion(math.radians(30.0), math.radians(10.0), math.radians(20.0))
    C_BO = np.empty((3, 3))
    kernel.dcm_BN(q_BO, C_BO)
    orbit_rate = np.array([0.0, -CHEN2009_ORBIT_RATE_RAD_S, 0.0])
    # ω_BN_B = (0, −n, 0): the wheel's momentum fixed in inertial space, as B-dot leaves it.
    omega_BO = orbit_rate - C_BO @ orbit_rate
    initial = InitialState(tuple(q_BO), tuple(omega_BO), table1.WHEEL_BIAS_N_M_S)
    return chen2009_storm_scenario(duration_s=12_000.0, seed=2009, initial=initial)


def _full_sequence_scenario():
    # The full 35,000 s sequence (spin-up, B-dot, acquisition) from the first seeded random
    # tumble, at the recipes' σ.
    initial = table1.random_tumbles(1)[0]
    return chen2009_storm_scenario(duration_s=35_000.0, seed=2009, initial=initial)


#: The two comparisons checked against Table I: scenario builder and design bandwidth σ.
_TABLES = {
    "short scenario": (_short_scenario, table1.SIGMA),
    "full sequence": (_full_sequence_scenario, table1.SIGMA),
}


@pytest.fixture(scope="module")
def tables():
    results = {}
    for name, (scenario, sigma) in _TABLES.items():
        campaign = run_campaign(table1.table_cases(scenario(), sigma=sigma), processes=2)
        results[name] = {c.label: r for c, r in zip(campaign.cases, campaign.results, strict=True)}
    return results


@pytest.fixture(scope="module")
def short_table(tables):
    return tables["short scenario"]


def test_the_three_runs_share_scenario_and_seed(short_table):
    results = list(short_table.values())
    assert {r.seed for r in results} == {2009}
    assert {r.scenario_name for r in results} == {"chen2009_storm"}
    # Same initial state: the first stored sample is identical for the three runs.
    first = [r.q_BO[0] for r in results]
    np.testing.assert_array_equal(first[0], first[1])
    np.testing.assert_array_equal(first[0], first[2])


# Paper (Table I): μ 1.366e4 s < quasi-PD 1.940e4 s < classical PD 2.867e4 s.  Measured here
# (magrobust, seed 2009): short scenario μ 3,423 s, quasi-PD 3,519 s, classical PD 4,001 s.
# The full sequence at the recipes' σ = 0.064 does not reproduce it; magrobust's survey
# (`--tumbles 8 --sigmas ...`) finds the ordering from two of eight tumbles at σ = 0.064
# (from all eight at σ = 0.03, a bandwidth chosen after the fact, so not tested here).
_TIME_NOT_REPRODUCED = (
    "Chen 2009 Table I time ordering not reproduced by the full sequence at the recipes' "
    "sigma 0.064 from the first seeded tumble: mu 19,156 s < classical PD 20,218 s < "
    "quasi-PD 22,010 s"
)


@pytest.mark.parametrize(
    "name",
    [
        "short scenario",
        pytest.param(
            "full sequence", marks=pytest.mark.xfail(strict=True, reason=_TIME_NOT_REPRODUCED)
        ),
    ],
)
def test_recovery_time_ordering_of_table_i(tables, name):
    times = {k: r.recovery_time_s for k, r in tables[name].items()}
    assert all(t is not None for t in times.values()), times
    assert times["mu-synthesis"] < times["quasi-PD"] < times["classical PD"], times


_ENERGY_NOT_REPRODUCED = (
    "Chen 2009 Table I energy ordering (mu 5.743e5 < quasi-PD 7.915e5 < classical PD 1.140e6) "
    "not reproduced: measured here (eq. 35 up to recovery) {}."
)


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(
            name,
            marks=pytest.mark.xfail(strict=True, reason=_ENERGY_NOT_REPRODUCED.format(measured)),
        )
        for name, measured in (
            (
                "short scenario",
                "classical PD 7.26e4 < quasi-PD 9.19e4 < mu 9.24e4; a quasi-PD whose model omits "
                "the wheel spends 7.50e4 and recovers in the PD's time (4,004 s against 4,001 "
                "s), so the extra dipole buys the speed by cancelling the wheel's gyroscopic "
                "terms",
            ),
            (
                "full sequence",
                "classical PD 4.03e5 < mu 4.67e5 < quasi-PD 5.55e5 (the PD is cheapest in all "
                "40 runs of the survey)",
            ),
        )
    ],
)
def test_energy_ordering_of_table_i(tables, name):
    energies = {k: r.energy for k, r in tables[name].items()}
    assert energies["mu-synthesis"] < energies["quasi-PD"] < energies["classical PD"], energies


def test_own_mu_rows_fly_magrobusts_synthesized_controllers_beside_the_papers_mu_row():
    # --own-mu: the flagship recipe's D-K controller and the same design with the paper's W2
    # (examples/recipes/chen2009_mu_paper_weights.yaml) in place of the printed K(z).
    K = table1.magrobust_mu_controller()
    printed = table1.scaled_mu_design()["K"]
    assert (K.nstates, K.dt) == (5, 0.1)
    # DC gain of the printed K(s) (Chen et al. 2009, §V.A): −7.9542·5·0.4·0.02247·9.971e−4 /
    # (4.989·0.577·0.3081·0.1·0.02001) = −0.2008, kept by the scaling and the zoh.
    assert float(np.real(printed(1.0))) == pytest.approx(-0.2008, rel=1e-3)
    table = table1.run(duration_s=20.0, processes=1, own_mu=True)
    rows = {row["controller"]: row for row in table["rows"]}
    assert list(rows) == [*table1.PAPER_TABLE_I, *table1.OWN_MU_RECIPES]
    for label in table1.OWN_MU_RECIPES:
        assert rows[label]["paper"] == table1.PAPER_TABLE_I["mu-synthesis"]
    for row in rows.values():
        assert len(row["saturation_duty"]) == 3
        assert all(0.0 <= duty <= 1.0 for duty in row["saturation_duty"])


def test_saturation_duty_counts_each_torquer_at_its_limit():
    # Stored ticks of one run: x at +10 A m² twice, z at −10 once, y never at the limit.
    dipole = np.array([[10.0, 3.0, -1.0], [10.0, -9.99, 2.0], [1.0, 0.0, -10.0], [0, 0, 0]])
    result = SimpleNamespace(histories={"dipole_B_A_m2": dipole})
    assert table1.saturation_duty(result, 10.0) == [0.5, 0.0, 0.25]


def test_box_held_from_is_the_start_of_the_final_stretch_inside_the_box():
    t_s = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    euler = np.array([[30, 0, 0], [0, 5, 0], [0, 25, 0], [1, -19, 19], [0, 0, -20.0]])
    result = SimpleNamespace(histories={"t_s": t_s, "euler_BO_deg": euler})
    assert table1.box_held_from(result) == 30.0
    euler[-1, 2] = -20.5
    assert table1.box_held_from(result) is None


def test_random_tumbles_are_seeded_uniform_and_keep_the_default_rate():
    default_rate = np.linalg.norm(chen2009_storm_scenario().initial.omega_BO_B_rad_s)
    tumbles = table1.random_tumbles(2000, seed=7)
    assert table1.random_tumbles(3, seed=7) == tumbles[:3]
    assert table1.random_tumbles(3, seed=8) != tumbles[:3]
    q = np.array([t.q_BO for t in tumbles])
    rates = np.linalg.norm([t.omega_BO_B_rad_s for t in tumbles], axis=1)
    np.testing.assert_allclose(rates, default_rate, rtol=1e-12)
    assert all(t.h_wheel_N_m_s == 0.0 for t in tumbles)
    # Uniform on SO(3) ⇔ q uniform on the 3-sphere: E[q_i²] = 1/4 (std of the mean of 2,000
    # samples 0.25/√2000 = 0.0056; 4σ tolerance).
    np.testing.assert_allclose(np.mean(q**2, axis=0), 0.25, atol=0.023)


def test_paper_ordering_counts_an_unrecovered_run_as_slowest():
    def rows(mu, quasi, pd):
        values = {"mu-synthesis": mu, "quasi-PD": quasi, "classical PD": pd}
        return [{"controller": k, "recovery_time_s": v} for k, v in values.items()]

    assert table1.paper_ordering(rows(1.0, 2.0, 3.0), "recovery_time_s")
    assert table1.paper_ordering(rows(1.0, 2.0, None), "recovery_time_s")
    assert not table1.paper_ordering(rows(1.0, None, 3.0), "recovery_time_s")
    assert not table1.paper_ordering(rows(2.0, 1.0, 3.0), "recovery_time_s")


def test_save_plots_draws_the_sweep_tumbles_and_bandwidth_with_unrecovered_runs(tmp_path):
    def row(label, x_key, x, time_s, energy, **extra):
        return {"controller": label, x_key: x, "recovery_time_s": time_s, "energy": energy, **extra}

    output = {
        "sweep": [
            row(label, "storm_factor", f, t, 1e5)
            for label in table1.PAPER_TABLE_I
            for f, t in ((0.4, 2e4), (0.4, None), (1.0, 1e4))
        ],
        "tumbles": [
            row(label, "pitch_axis_error_at_acquisition_deg", 50.0 + k, t, 2e5, sigma=sigma)
            for label in table1.PAPER_TABLE_I
            for k in range(2)
            for sigma, t in ((table1.SIGMA, 1e4 + k), (0.03, None if k else 2e4))
        ],
    }
    folder = tmp_path / "new" / "figures"  # created by save_plots
    paths = table1.save_plots(output, str(folder))
    assert [p.name for p in paths] == [
        "chen2009_table1_sweep.png",
        "chen2009_table1_tumbles.png",
        "chen2009_table1_bandwidth.png",
    ]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths)
    # One σ: no bandwidth figure; rows without a σ are the default design's.
    one_sigma = {
        "tumbles": [{k: v for k, v in r.items() if k != "sigma"} for r in output["tumbles"]]
    }
    assert [p.name for p in table1.save_plots(one_sigma, str(tmp_path))] == [
        "chen2009_table1_tumbles.png"
    ]
    # One σ other than the default: its tumble figure.
    only_low = {"tumbles": [r for r in output["tumbles"] if r["sigma"] == 0.03]}
    assert [p.name for p in table1.save_plots(only_low, str(tmp_path))] == [
        "chen2009_table1_tumbles.png"
    ]
    assert table1.save_plots({}, str(tmp_path)) == []
