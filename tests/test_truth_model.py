"""Tests of the truth model (issue 4): the compiled tick against the NumPy references,
conservation laws, gravity-gradient libration, B-dot detumbling, the magnetorquers with time
sharing, sensor noise statistics, the storm, determinism and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from magrobust.errors import ControllerOutputError, InvalidInputError
from magrobust.sim import kernel as K
from magrobust.sim.attitude import (
    dcm_from_quaternion,
    quaternion_multiply,
    rk4_step,
    rotational_kinetic_energy,
    total_angular_momentum_N,
)
from magrobust.sim.environment.frames import ecef_to_eci, eci_to_ecef
from magrobust.sim.environment.grid import EnvironmentGrid, prepare_environment
from magrobust.sim.environment.igrf import igrf
from magrobust.sim.fsw import BdotController, Command, ZeroController
from magrobust.sim.result import SimulationResult, euler_321_from_quaternion, recovery_time
from magrobust.sim.scenario import (
    CHEN2009_ORBIT_ELEMENTS,
    Disturbances,
    InitialState,
    RecoveryCriterion,
    Scenario,
    SensorNoise,
    StormProfile,
    chen2009_storm_scenario,
    euler_321_to_quaternion,
)
from magrobust.sim.simulator import simulate
from magrobust.sim.spacecraft import CHEN2009_SPACECRAFT, Spacecraft

MU = 3.986004418e14
A_M = CHEN2009_ORBIT_ELEMENTS["a_m"]
N_RAD_S = math.sqrt(MU / A_M**3)  # mean motion of the paper's orbit
ORBIT_PERIOD_S = 2 * math.pi / N_RAD_S  # ≈ 5510 s
QUIET = dict(
    disturbances=Disturbances(gravity_gradient=False, aerodynamic=False, residual_dipole=False),
    storm=StormProfile(mode="none"),
    sensors=SensorNoise(0.0, 0.0, 0.0),
)
CIRCULAR = dict(CHEN2009_ORBIT_ELEMENTS, e=0.0)


class ConstantDipole:
    """Commands the same dipole on every tick (the truth model applies it on even ticks)."""

    def __init__(self, dipole, wheel_torque=0.0):
        self.name = "constant"
        self.command = Command(np.asarray(dipole, dtype=float), wheel_torque)

    def step(self, measurements):
        return self.command


def _state_N(result, inertia):
    state = np.concatenate(
        [result.q_BN, result.omega_BN_B_rad_s, result.h_wheel_N_m_s[:, None]], axis=1
    )
    return total_angular_momentum_N(state, inertia), rotational_kinetic_energy(state, inertia)


def test_kernel_tick_equals_the_numpy_rk4_reference_with_a_held_torque():
    # Reference: magrobust.sim.attitude.rk4_step (NumPy, tested against eq. 5 and analytic
    # precession).  Torque-free body + wheel torque held over the tick; equal to round-off.
    scenario = Scenario(orbit=CIRCULAR, duration_s=10.0, **QUIET)
    env = prepare_environment(scenario, CHEN2009_SPACECRAFT)
    p = K.pack_params(CHEN2009_SPACECRAFT, scenario)
    work = np.zeros(K.WORK_SIZE)
    x0 = np.array([0.8, 0.2, -0.4, 0.4, 0.05, -0.08, 0.03, 0.1])
    x0[:4] /= np.linalg.norm(x0[:4])
    work[:8] = x0
    draws = np.ones((scenario.n_ticks + 1, K.DRAW_SIZE))
    rows = np.zeros((3, K.MEAS_SIZE))
    applied = np.zeros((scenario.n_ticks + 1, 4))
    status = K.tick(work, 1, 0.0, 0.0, 0.0, 0.004, env.table, draws, p, rows, 0, applied)
    assert status == K.OK
    reference = rk4_step(x0, 0.1, (0.0, 0.0, 0.0), 0.004, CHEN2009_SPACECRAFT.inertia)
    # numba (LLVM) and NumPy may order the RK4 sums differently: a few ulps of the state.
    ulps = 8 * np.finfo(float).eps * np.abs(reference).max()
    np.testing.assert_allclose(work[:8], reference, rtol=0, atol=ulps)


def test_kernel_dcm_and_quaternion_conversions_match_the_convention_module():
    rng = np.random.default_rng(4)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q *= np.sign(q[0])
        C = np.empty((3, 3))
        K.dcm_BN(q, C)
        # entries of |C| ≤ 1, sums of three products: a few ulps of 1, on any compiler
        np.testing.assert_allclose(C, dcm_from_quaternion(q), rtol=0, atol=8 * np.finfo(float).eps)
        back = np.empty(4)
        K.quaternion_from_dcm(C, back)
        np.testing.assert_allclose(back, q, rtol=0, atol=1e-14)


def test_euler_321_round_trip_and_single_axis_meaning():
    for roll, pitch, yaw in [(0.3, -0.2, 1.0), (-2.0, 1.2, -3.0), (0.0, 0.0, 0.5)]:
        q = euler_321_to_quaternion(roll, pitch, yaw)
        np.testing.assert_allclose(euler_321_from_quaternion(q), [roll, pitch, yaw], atol=1e-14)
    # A pure pitch of θ about y rotates O into B: C_BO = R2(θ) (passive).
    theta = 0.4
    C = dcm_from_quaternion(euler_321_to_quaternion(0.0, theta, 0.0))
    expected = np.array(
        [[math.cos(theta), 0, -math.sin(theta)], [0, 1, 0], [math.sin(theta), 0, math.cos(theta)]]
    )
    np.testing.assert_allclose(C, expected, atol=1e-15)


def test_torque_free_body_conserves_momentum_and_energy_over_one_orbit_at_0p1s():
    # Issue 4 acceptance: |H| in N and kinetic energy conserved to ≤ 1e-9 relative over one
    # orbit at the 0.1 s step (rigid body, wheel stopped, no torque of any kind).
    scenario = Scenario(
        orbit=CIRCULAR,
        duration_s=ORBIT_PERIOD_S,
        initial=InitialState(
            q_BO=(0.9, 0.1, -0.3, 0.2), omega_BO_B_rad_s=np.radians([2.0, -3.0, 1.5])
        ),
        perturbations=(),
        decimation=100,
        **QUIET,
    )
    result = simulate(scenario, ZeroController())
    H, T = _state_N(result, CHEN2009_SPACECRAFT.inertia)
    H_norm = np.linalg.norm(H, axis=1)
    assert np.max(np.abs(H_norm / H_norm[0] - 1)) <= 1e-9
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / H_norm[0] <= 1e-9  # the vector, too
    assert np.max(np.abs(T / T[0] - 1)) <= 1e-9


def test_wheel_spin_up_conserves_total_momentum_and_respects_the_torque_limit():
    # Newton's third law: the wheel's reaction keeps C_NB (I ω + h ŷ) constant; the motor
    # limit (0.01 N m, CHEN2009_SPACECRAFT) caps the spin-up rate; the momentum limit caps h.
    scenario = Scenario(orbit=CIRCULAR, duration_s=80.0, perturbations=(), decimation=1, **QUIET)
    controller = BdotController(
        gain_A_m2_s_per_T=1e-30, wheel_momentum_target_N_m_s=0.4, wheel_gain_per_s=10.0
    )
    result = simulate(scenario, controller)
    H, _ = _state_N(result, CHEN2009_SPACECRAFT.inertia)
    # RK4 truncation at 0.1 s leaves ~2e-11 N m s after 80 s, 5e-11 of the wheel's 0.4 N m s.
    assert np.max(np.linalg.norm(H - H[0], axis=1)) <= 1e-10
    torque = result.wheel_torque_N_m
    assert np.max(np.abs(torque)) <= CHEN2009_SPACECRAFT.wheel_max_torque_N_m + 1e-15
    assert result.h_wheel_N_m_s[200] == pytest.approx(0.01 * 20.0, abs=1e-12)  # saturated ramp
    assert result.h_wheel_N_m_s[-1] == pytest.approx(0.4, abs=1e-6)
    over = simulate(scenario, ConstantDipole([0, 0, 0], wheel_torque=1.0))
    assert np.max(over.h_wheel_N_m_s) <= CHEN2009_SPACECRAFT.wheel_max_momentum_N_m_s + 1e-15


def test_gravity_gradient_pitch_libration_frequency():
    # Small-angle pitch libration in a circular orbit: ω_p = n sqrt(3 (Ix − Iz) / Iy)
    # (Wertz 1978, §18.3; Hughes, Spacecraft Attitude Dynamics §9.4).  Principal axes with
    # Ix > Iz so that pitch is stable; 1° initial pitch, gravity gradient only, two-body orbit.
    inertia = np.diag([1.3, 1.6, 1.2])
    spacecraft = Spacecraft(inertia_B_kg_m2=inertia, wheel_nominal_momentum_N_m_s=0.0)
    scenario = Scenario(
        orbit=CIRCULAR,
        duration_s=4 * ORBIT_PERIOD_S,
        perturbations=(),
        initial=InitialState(q_BO=euler_321_to_quaternion(0.0, math.radians(1.0), 0.0)),
        disturbances=Disturbances(gravity_gradient=True, aerodynamic=False, residual_dipole=False),
        storm=StormProfile(mode="none"),
        sensors=SensorNoise(0.0, 0.0, 0.0),
        decimation=10,
    )
    result = simulate(scenario, ZeroController(), spacecraft)
    pitch = result.euler_BO_deg[:, 1]
    t = result.t_s
    crossings = t[:-1][(pitch[:-1] > 0) & (pitch[1:] <= 0)]
    measured = 2 * math.pi / np.mean(np.diff(crossings))
    expected = N_RAD_S * math.sqrt(3 * (1.3 - 1.2) / 1.6)
    assert abs(measured / expected - 1) <= 0.01
    assert np.max(np.abs(result.euler_BO_deg[:, [0, 2]])) < 1e-6  # pitch stays decoupled


def test_bdot_detumbles_to_about_twice_the_orbit_rate():
    # Stickler & Alfriend (1974) / Avanzini & Giulietti (2012): with B-dot alone a body in a
    # near-polar orbit settles to a spin of about 2n, following the field line that turns at
    # twice the orbit rate.  Case: the paper's altitude, i = 87°, tilted dipole field, no wheel,
    # no disturbances, from a 4°/s tumble, 3 orbits (k = 5e6 A m² s/T settles within one).
    # The 2n is the rate at which the field direction turns in inertial space; it is measured
    # here from the run's own field samples (B_N = C_NB B_B), where its orbit mean must be 2n
    # to 1 % (measured 2.00 n); the body follows it from below (B-dot damps the rate relative
    # to the field), the mean of the last orbit within 10 % (measured 1.88 n).
    scenario = Scenario(
        orbit=dict(CIRCULAR, i_deg=87.0),
        duration_s=3 * ORBIT_PERIOD_S,
        perturbations=(),
        field_model="dipole",
        initial=InitialState(q_BO=(0.7, 0.5, 0.1, -0.5), omega_BO_B_rad_s=np.radians([2, -3, 1.5])),
        decimation=50,
        **QUIET,
    )
    result = simulate(scenario, BdotController(gain_A_m2_s_per_T=5e6))
    rate = np.linalg.norm(result.omega_BN_B_rad_s, axis=1)
    last = result.t_s >= result.t_s[-1] - ORBIT_PERIOD_S
    assert rate[0] > 30 * N_RAD_S
    C_BN = np.array([dcm_from_quaternion(q) for q in result.q_BN])
    B_N = np.einsum("kji,kj->ki", C_BN, result.B_B_T)
    b = B_N / np.linalg.norm(B_N, axis=1, keepdims=True)
    field_rate = np.linalg.norm(np.cross(b, np.gradient(b, result.t_s, axis=0)), axis=1)
    assert np.mean(field_rate[last]) == pytest.approx(2 * N_RAD_S, rel=0.01)
    assert 0.9 * np.mean(field_rate[last]) <= np.mean(rate[last]) <= np.mean(field_rate[last])


def test_magnetorquers_saturate_share_time_and_torque_perpendicular_to_b():
    scenario = Scenario(orbit=CIRCULAR, duration_s=20.0, decimation=1, **QUIET)
    result = simulate(scenario, ConstantDipole([50.0, -3.0, 12.0]))
    dipole = result.dipole_B_A_m2
    even = np.arange(dipole.shape[0] - 1) % 2 == 0
    np.testing.assert_array_equal(dipole[:-1][even], np.tile([10.0, -3.0, 10.0], (even.sum(), 1)))
    np.testing.assert_array_equal(dipole[:-1][~even], 0.0)  # odd ticks: magnetometer samples
    torque = np.cross(dipole, result.B_B_T)
    along_B = np.abs(np.einsum("ij,ij->i", torque, result.B_B_T))
    scale = np.linalg.norm(torque, axis=1) * np.linalg.norm(result.B_B_T, axis=1)
    assert np.all(along_B <= 1e-14 * scale)
    # J (eq. 35) of the applied dipole: ½ |m|² Ts on every even tick.
    expected = 0.5 * (100 + 9 + 100) * 0.1 * 100
    assert result.energy_total == pytest.approx(expected, rel=1e-12)


def test_sensor_noise_statistics_match_the_3_sigma_values():
    # The paper's 3σ values: attitude 0.05°, rate 0.005°/s, magnetometer 20 nT.  Sample std
    # over 20,000 ticks (10,000 magnetometer samples): relative standard error < 1 %; 4 %.
    scenario = Scenario(
        orbit=CIRCULAR,
        duration_s=2000.0,
        decimation=1,
        disturbances=Disturbances(False, False, False),
        storm=StormProfile(mode="none"),
        sensors=SensorNoise(),
    )
    result = simulate(scenario, ZeroController())
    rate_error = result.omega_BN_B_meas_rad_s - result.omega_BN_B_rad_s
    np.testing.assert_allclose(np.std(rate_error, axis=0), math.radians(0.005) / 3, rtol=0.04)
    dq = quaternion_multiply(result.q_BO_meas, result.q_BO * np.array([1, -1, -1, -1]))
    angle_error = 2 * dq[:, 1:] * np.sign(dq[:, :1])
    np.testing.assert_allclose(np.std(angle_error, axis=0), math.radians(0.05) / 3, rtol=0.04)
    odd = np.arange(result.t_s.size) % 2 == 1
    mag_error = result.B_meas_B_T[odd] - result.B_B_T[odd]
    np.testing.assert_allclose(np.std(mag_error, axis=0), 20e-9 / 3, rtol=0.04)
    # Between samples the magnetometer value is held.
    np.testing.assert_array_equal(result.B_meas_B_T[2::2], result.B_meas_B_T[1:-1:2])


def test_storm_scales_the_true_field_per_body_axis_within_the_bounds():
    scenario = chen2009_storm_scenario(duration_s=7200.0, decimation=10)
    scenario_calm = chen2009_storm_scenario(
        duration_s=7200.0, decimation=10, storm=StormProfile("none")
    )
    stormy = simulate(scenario, ZeroController())
    calm = simulate(scenario_calm, ZeroController())
    # Same seed and zero control: the attitude differs only through the residual-dipole
    # torque, so compare the field with the undisturbed field rotated by each run's attitude.
    env = prepare_environment(scenario, CHEN2009_SPACECRAFT)
    for result, storm in ((stormy, True), (calm, False)):
        B_N = np.interp(result.t_s, env.t_s, env.B_N_T[:, 0])[:, None] * 0  # shape helper
        B_N = np.stack([np.interp(result.t_s, env.t_s, env.B_N_T[:, i]) for i in range(3)], 1)
        B_B = np.einsum("nij,nj->ni", dcm_from_quaternion(result.q_BN), B_N)
        ratio = result.B_B_T / B_B
        if storm:
            assert np.all((ratio >= 0.4 - 1e-9) & (ratio <= 0.8 + 1e-9))
            assert np.ptp(ratio, axis=0).min() > 0.05  # it does vary over two hours
        else:
            np.testing.assert_allclose(ratio, 1.0, rtol=1e-9)


def test_environment_grid_interpolation_error_is_far_below_the_sensor_noise():
    # The 1 s grid with linear interpolation against the direct evaluation at mid-points.
    scenario = chen2009_storm_scenario(duration_s=3000.0)
    env = prepare_environment(scenario, CHEN2009_SPACECRAFT)
    fine = Scenario(orbit=scenario.orbit, duration_s=3000.0, environment_step_s=0.5)
    env_fine = prepare_environment(fine, CHEN2009_SPACECRAFT)
    mid = env_fine.table[1:-4:2]  # t = 0.5, 1.5, ...
    interpolated = 0.5 * (env.table[:-2] + env.table[1:-1])[: mid.shape[0]]
    position_error = np.linalg.norm(mid[:, 0:3] - interpolated[:, 0:3], axis=1)
    field_error = np.linalg.norm(mid[:, 6:9] - interpolated[:, 6:9], axis=1)
    assert np.max(position_error) < 1.2  # m (g h²/8 ≈ 1.1 m)
    assert np.max(field_error) < 0.3e-9  # T, against the magnetometer's 20 nT
    # And the grid's field is IGRF degree 10 rotated to N.
    t = env.t_s[:5]
    r_E = eci_to_ecef(env.r_N_m[:5], 2005.0, t)
    np.testing.assert_allclose(
        env.B_N_T[:5], ecef_to_eci(igrf(r_E, 2005.0, 10), 2005.0, t), rtol=0, atol=1e-15
    )


def test_same_seed_same_numbers_and_another_seed_other_noise():
    scenario = chen2009_storm_scenario(duration_s=300.0)
    a = simulate(scenario, BdotController())
    b = simulate(scenario, BdotController())
    c = simulate(chen2009_storm_scenario(duration_s=300.0, seed=7), BdotController())
    for name in a.histories:
        np.testing.assert_array_equal(a.histories[name], b.histories[name])
    assert a.summary() | {"wall_time_s": 0} == b.summary() | {"wall_time_s": 0}
    assert not np.array_equal(a.B_meas_B_T, c.B_meas_B_T)


def test_recovery_time_is_the_start_of_the_final_unbroken_stretch():
    t = np.arange(10.0)
    ok = np.array([0, 1, 1, 0, 0, 1, 1, 1, 1, 1], dtype=bool)
    assert recovery_time(t, ok, 0.0) == 5.0
    assert recovery_time(t, ok, 5.0) is None  # the stretch lasts 4 s
    assert recovery_time(t, ~ok, 0.0) is None  # not recovered at the end
    assert recovery_time(t, np.ones(10, bool), 9.0) == 0.0


def test_recovery_energy_counts_up_to_the_recovery_time():
    scenario = Scenario(
        orbit=CIRCULAR,
        duration_s=100.0,
        decimation=1,
        recovery=RecoveryCriterion(180.0, 1e6, 0.0),  # holds from the start
        **QUIET,
    )
    result = simulate(scenario, ConstantDipole([1.0, 0.0, 0.0]))
    assert result.recovery_time_s == 0.0
    assert result.energy == 0.0
    assert result.energy_total == pytest.approx(0.5 * 0.1 * 500, rel=1e-12)


def test_to_npz_round_trip(tmp_path):
    result = simulate(chen2009_storm_scenario(duration_s=50.0), BdotController())
    path = result.to_npz(tmp_path / "run.npz")
    with np.load(path) as data:
        np.testing.assert_array_equal(data["euler_BO_deg"], result.euler_BO_deg)
        assert str(data["units/omega_BO_B_rad_s"]) == "rad/s"
        assert float(data["metrics/energy"]) == result.energy


def test_nan_from_a_controller_stops_the_run_naming_tick_and_controller():
    class Faulty:
        name = "faulty-fsw"

        def step(self, m):
            return Command(np.array([0.0, math.nan if m.tick == 7 else 0.0, 0.0]), 0.0)

    with pytest.raises(ControllerOutputError, match=r"'faulty-fsw'.*tick 7 \(t = 0\.7 s\)"):
        simulate(chen2009_storm_scenario(duration_s=5.0), Faulty())
    with pytest.raises(ControllerOutputError, match="three components"):
        simulate(chen2009_storm_scenario(duration_s=5.0), ConstantDipole([1.0, 2.0]))


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: Spacecraft(inertia_B_kg_m2=np.diag([1.0, -1.0, 1.0])), "positive definite"),
        (
            lambda: Spacecraft(inertia_B_kg_m2=[[1, 2, 0], [2, 1, 0], [0, 0, 1]]),
            "positive definite",
        ),
        (lambda: Scenario(orbit=dict(CHEN2009_ORBIT_ELEMENTS, e=1.2)), "closed orbit"),
        (
            lambda: Scenario(orbit=dict(CHEN2009_ORBIT_ELEMENTS, a_m=6400e3, e=0.0)),
            "perigee altitude",
        ),
        (lambda: Scenario(integrator_step_s=0.03), "does not divide"),
        (lambda: Scenario(environment_step_s=0.25), "whole multiple"),
        (lambda: Scenario(field_model="wmm"), "field_model"),
        (lambda: StormProfile(mode="constant", factors=(0.3, 0.5, 0.5)), r"\[0.4, 0.8\]"),
        (lambda: simulate(Scenario(duration_s=1.0), object()), "no step"),
    ],
)
def test_bad_input_is_explained(build, message):
    with pytest.raises(InvalidInputError, match=message):
        build()


def test_integrator_substeps_converge_at_fourth_order():
    # RK4 with the integrator step dividing the control period: the observed order
    # log2(e(h)/e(h/2)) is 4.  The order is only measurable where truncation error dominates
    # round-off, so the body tumbles fast (about 1 rad/s: errors ~ (ω h)⁴) and both errors are
    # asserted to lie far above round-off (~1e-15 here) before their ratio is used.  The
    # reference run at h/32 has an error (1/32)⁴ ≈ 1e-6 times e(h), negligible.  The
    # environment is interpolated linearly between 1 s rows, whose kinks fall on step
    # boundaries, so it does not spoil the order.
    initial = InitialState(q_BO=(1.0, 0.0, 0.0, 0.0), omega_BO_B_rad_s=(0.6, -0.8, 0.4))

    def final(step):
        scenario = chen2009_storm_scenario(
            duration_s=20.0, integrator_step_s=step, sensors=SensorNoise(0, 0, 0), initial=initial
        )
        return simulate(scenario, ConstantDipole([5.0, -5.0, 5.0])).omega_BN_B_rad_s[-1]

    reference = final(0.1 / 32)
    e1 = np.linalg.norm(final(0.1) - reference)
    e2 = np.linalg.norm(final(0.05) - reference)
    assert e1 > e2 > 1e-10  # truncation error ≫ round-off (measured 4.2e-8 and 2.6e-9)
    assert np.log2(e1 / e2) == pytest.approx(4.0, abs=0.3)


def test_a_grid_from_samples_reproduces_the_prepared_grid_run():
    scenario = chen2009_storm_scenario(duration_s=60.0)
    env = prepare_environment(scenario, CHEN2009_SPACECRAFT)
    samples = EnvironmentGrid.from_samples(
        env.t_s, env.r_N_m, env.v_N_m_s, env.B_N_T, env.table[:, K.ENV_RHO]
    )
    a = simulate(scenario, BdotController(), environment=env)
    b = simulate(scenario, BdotController(), environment=samples)
    np.testing.assert_array_equal(a.q_BN, b.q_BN)
    with pytest.raises(InvalidInputError, match="another orbit"):
        simulate(
            chen2009_storm_scenario(duration_s=60.0, field_model="dipole"),
            BdotController(),
            environment=env,
        )
    with pytest.raises(InvalidInputError, match="uniformly spaced"):
        EnvironmentGrid.from_samples(env.t_s[1:], env.r_N_m[1:], env.v_N_m_s[1:], env.B_N_T[1:])


def test_bdot_takes_a_5_deg_s_tumble_below_0p5_deg_s_in_the_paper_orbit():
    # Issue 5, acceptance 3: the paper's orbit and storm (field at 40–80 %), all disturbances
    # and noise, wheel stopped, 5 °/s tumble; the default gain 5e6 A m² s/T: below 0.5 °/s
    # within the 10,000 s run, and it stays there (measured: from t = 7,295 s on, 1.3 orbits;
    # not asserted, it is the path of a noisy run).
    initial = InitialState(q_BO=(1, 0, 0, 0), omega_BO_B_rad_s=np.radians([3.0, -4.0, 0.0]))
    scenario = chen2009_storm_scenario(duration_s=10_000.0, initial=initial, decimation=50)
    result = simulate(scenario, BdotController())
    rate_deg_s = np.degrees(np.linalg.norm(result.omega_BN_B_rad_s, axis=1))
    assert rate_deg_s[0] == pytest.approx(5.0, abs=0.1)
    below = np.flatnonzero(rate_deg_s < 0.5)
    assert below.size and np.all(rate_deg_s[below[0] :] < 0.5)
    # Not faster than the torquers allow (Euler's law, the wheel stopped: d|H|/dt ≥ −|τ|).
    # |m × B| ≤ √3 m_max |B| (10 A m² per axis), applied on every other tick only (time
    # sharing, Chen, Jing & Li 2009 §IV.C), plus the disturbances: gravity gradient
    # ≤ 3n²(I_max − I_min)/2 (Wertz 1978, §17.2), the 0.1 A m² residual dipole ≤ 0.1 |B|, and
    # drag ≤ ½ρv²C_d A |r_cp| ≤ 4e-5 N m (ρ ≤ 1e-10 kg/m³ above the orbit's 280 km perigee
    # altitude, v ≤ 7.9 km/s, C_d A = 0.55 m², |r_cp| = 2.2 cm).  The field is sampled every
    # 5 s here; 5 % on its largest sample covers its change between samples (< 1 %).
    H = np.linalg.norm(result.omega_BN_B_rad_s @ CHEN2009_SPACECRAFT.inertia.T, axis=1)
    field_max_T = 1.05 * np.max(np.linalg.norm(result.B_B_T, axis=1))
    moments = np.linalg.eigvalsh(CHEN2009_SPACECRAFT.inertia)
    n = math.sqrt(3.986004418e14 / 6743.14e3**3)
    torque_max = (
        0.5 * math.sqrt(3.0) * 10.0 * field_max_T
        + 1.5 * n**2 * (moments[-1] - moments[0])
        + 0.1 * field_max_T
        + 4e-5
    )
    t_below = result.t_s[below[0]]
    assert t_below >= (H[0] - H[below[0]]) / torque_max


def _stored_run(euler_deg, events):
    t_s = 10.0 * np.arange(len(euler_deg))
    histories = {
        "t_s": t_s,
        "euler_BO_deg": np.asarray(euler_deg, dtype=float),
        "omega_BO_B_rad_s": np.tile(np.radians([0.01, -0.02, 0.005]), (t_s.size, 1)),
        "energy": 10.0 * t_s,
    }
    return SimulationResult(
        "s", "c", histories, None, 0.0, 0.0, (0.0,) * 3, (0.0,) * 3, 0.0, 0.0, 4, 0.1, 1, events
    )


def test_euler_box_entry_is_the_first_sample_in_acquisition_with_every_angle_inside(tmp_path):
    euler = [
        [5.0, 5.0, 5.0],  # inside, but B-dot still running: a tumble passing through
        [30.0, 0.0, 0.0],
        [19.9, -20.0, 3.0],  # the first inside once acquisition runs (±20° inclusive)
        [1.0, 1.0, 1.0],
    ]
    run = _stored_run(euler, ((0.0, "detumble"), (10.0, "acquisition")))
    entry = run.euler_box_entry(20.0)
    assert (entry["time_s"], entry["energy"]) == (20.0, 200.0)
    assert entry["attitude_error_deg"] == [19.9, -20.0, 3.0]
    np.testing.assert_allclose(entry["rate_error_deg_s"], [0.01, -0.02, 0.005], rtol=1e-12)
    assert run.euler_box_entry(10.0)["time_s"] == 30.0
    summary = run.summary()
    assert summary["box_entry_time_s"] == 20.0
    assert summary["box_entry_attitude_error_deg"] == [19.9, -20.0, 3.0]
    stored = np.load(run.to_npz(tmp_path / "run.npz"))
    assert float(stored["metrics/box_entry_energy"]) == 200.0
    # Phases that never reach acquisition: never entered; no phases at all: from t = 0.
    never = _stored_run(euler, ((0.0, "detumble"),)).euler_box_entry(20.0)
    assert never == dict.fromkeys(("time_s", "energy", "attitude_error_deg", "rate_error_deg_s"))
    assert _stored_run(euler, ()).euler_box_entry(20.0)["time_s"] == 0.0
    assert np.isnan(
        np.load(_stored_run(euler[1:2], ()).to_npz(tmp_path / "x.npz"))["metrics/box_entry_time_s"]
    )
