"""Tests of the D-scale magnitude fit (magrobust.synthesis.dscale_fit).

Truth values: every "known" system below is constructed in the test, so its magnitude,
poles and zeros are analytic.  The fit stops once the weighted RMS log error is below 1e-8,
so on exact data of the true order the roots come back to about 1e-7 relative; the
tolerances (1e-5 relative on roots, 1e-5 dB on magnitude) leave a margin for the
conditioning of each case.  The SB10YD comparison uses slycot 0.7.1 (SLICOT SB10YD), the
routine behind MATLAB's old ``fitmag``.
"""

from __future__ import annotations

import dataclasses

import control as ct
import numpy as np
import pytest
import slycot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from magrobust.errors import InvalidInputError
from magrobust.synthesis.dscale_fit import (
    ROOT_RANGE_FACTOR,
    MagnitudeFit,
    fit_dscale,
    fitmagfrd,
    minimum_phase_rad,
)


def _response(zeros, poles, gain, omega):
    s = 1j * np.asarray(omega)
    num = np.prod([s - z for z in zeros], axis=0) if len(zeros) else np.ones_like(s)
    den = np.prod([s - p for p in poles], axis=0) if len(poles) else np.ones_like(s)
    return gain * num / den


def _pair(wn, zeta):
    """Roots of s² + 2ζω_n s + ω_n² (ζ < 1)."""
    re, im = -zeta * wn, wn * np.sqrt(1.0 - zeta**2)
    return [complex(re, im), complex(re, -im)]


def _evaluate(system, omega):
    """Frequency response by direct solves (python-control's evaluation, through SLICOT TB05AD,
    loses about 1e-7 relative on realizations whose poles span eight decades)."""
    a, b, c, d = (np.asarray(m) for m in ct.ssdata(system))
    eye = np.eye(a.shape[0])
    return np.array([(c @ np.linalg.solve(1j * w * eye - a, b))[0, 0] for w in omega]) + d[0, 0]


def _sorted(roots):
    return np.sort_complex(np.asarray(roots, dtype=complex))


# Realization accuracy.  A biproper state space evaluates D(jω) = C (jωI − A)⁻¹B + D(∞).  Where
# |D(jω)| ≪ D(∞) that sum cancels: rounding C by ε relative moves it by about ε D(∞), so no
# realization stored in double precision reproduces |D(jω)| better than ε D(∞)/|D(jω)|
# relative (and D⁻¹ no better than ε |D(jω)|/D(∞)).  Rounding a root r by ε relative moves
# the response by ε |r|/|jω − r| (about ε/ζ at a resonance of damping ζ), in every form, the
# factored one included.  The allowed error is the product of the two,
#     ε · max(1, D(∞)/|D(jω)|) · (1 + Σ_r |r|/|jω − r|)     (sum over poles and zeros),
# times REALIZATION_ROUNDING_FACTOR for the operation count of the evaluation and what is left
# of the realization's own loss.  Over 5400 fits of random data like _magnitude_data's below
# (orders up to 5) the largest ratio of error to that product was 25, and on random-walk
# fits of orders 8-20 it was 17; a cascade pairing each pole with the nearest zeros (the
# realization before) exceeded 100 on 1 % of the same fits and reached 4·10⁸.
REALIZATION_ROUNDING_FACTOR = 100.0


def _root_conditioning(fit: MagnitudeFit):
    """``1 + Σ_r |r|/|jω − r|`` over the poles and zeros, on the grid."""
    roots = np.concatenate([fit.zeros_rad_s, fit.poles_rad_s])
    s = 1j * fit.omega_rad_s[:, None]
    return 1.0 + np.sum(np.abs(roots) / np.abs(s - roots), axis=1)


def _assert_realization_accurate(fit: MagnitudeFit):
    """The realization, its inverse, the reported roots and magnitude agree on the grid."""
    omega, magnitude = fit.omega_rad_s, fit.fitted_magnitude
    unit = np.finfo(float).eps * REALIZATION_ROUNDING_FACTOR * _root_conditioning(fit)
    cancellation = fit.gain / magnitude  # D(∞)/|D(jω)|
    factored = np.abs(_response(fit.zeros_rad_s, fit.poles_rad_s, fit.gain, omega))
    np.testing.assert_array_less(np.abs(factored / magnitude - 1.0), unit)
    d = _evaluate(fit.system, omega)
    d_inv = _evaluate(fit.inverse_system, omega)
    np.testing.assert_array_less(
        np.abs(np.abs(d) / magnitude - 1.0), unit * np.maximum(1.0, cancellation)
    )
    np.testing.assert_array_less(
        np.abs(d * d_inv - 1.0),
        unit * (np.maximum(1.0, cancellation) + np.maximum(1.0, 1.0 / cancellation)),
    )


def _assert_stable_minimum_phase(fit: MagnitudeFit):
    omega = fit.omega_rad_s
    lo, hi = omega[0] / ROOT_RANGE_FACTOR, omega[-1] * ROOT_RANGE_FACTOR
    assert fit.system.nstates == fit.order == fit.inverse_system.nstates
    assert fit.system.ninputs == fit.system.noutputs == 1
    assert fit.system.dt == 0 and fit.inverse_system.dt == 0
    for roots in (fit.system.poles(), fit.inverse_system.poles(), fit.poles_rad_s, fit.zeros_rad_s):
        roots = np.asarray(roots)
        assert np.all(roots.real < 0)
        magnitude = np.abs(roots)
        assert np.all(magnitude >= lo * (1 - 1e-9)) and np.all(magnitude <= hi * (1 + 1e-9))
        complex_roots = roots[np.abs(roots.imag) > 1e-9 * magnitude]
        damping = -complex_roots.real / np.abs(complex_roots)
        assert np.all(damping >= fit.min_damping * (1 - 1e-9))
    _assert_realization_accurate(fit)
    err_db = 20 * np.log10(fit.fitted_magnitude / fit.magnitude)
    assert fit.max_error_db == pytest.approx(np.max(np.abs(err_db)), rel=1e-9, abs=1e-12)
    assert fit.rms_error_db == pytest.approx(np.sqrt(np.mean(err_db**2)), rel=1e-9, abs=1e-12)
    assert fit.gain > 0


# --- Recovery of known stable minimum-phase systems from their exact magnitudes -----------

KNOWN_SYSTEMS = {
    # name: (zeros, poles, gain, grid)
    "lead (s+1)/(s+10)": ([-1.0], [-10.0], 1.0, np.logspace(-4, 3, 100)),
    "slow lag-lead 3(s+1e-3)/(s+1)": ([-1e-3], [-1.0], 3.0, np.logspace(-4, 3, 100)),
    "resonant 2nd order": (
        _pair(2.0, 0.5),
        _pair(1.0, 0.1),
        0.5,
        np.logspace(-2, 2, 120),
    ),
    "lightly damped 2nd order (ζ = 0.05)": (
        _pair(3.0, 0.6),
        _pair(1.0, 0.05),
        1.0,
        np.logspace(-1, 1, 200),
    ),
    "3rd order, real roots over five decades": (
        [-1e-3, -0.3, -100.0],
        [-1e-2, -3.0, -20.0],
        2.0,
        np.logspace(-4, 3, 100),
    ),
    "4th order, real and complex roots": (
        [-0.01, *_pair(3.0, 0.1), -50.0],
        [-0.1, *_pair(1.0, 0.5), -300.0],
        0.2,
        np.logspace(-4, 3, 100),
    ),
    # The next two need a lead and a lag section active at the same frequencies; a cascade
    # of nearest-frequency pairs loses 10⁵–10⁶ times the realization bound on them.
    "bump, +80 dB over eight decades (lead and lag at once)": (
        [*_pair(0.01, 0.15), *_pair(1e5, 0.1)],
        [*_pair(1.0, 0.1), *_pair(20.0, 0.1)],
        1.0,
        np.logspace(-3, 5.5, 120),
    ),
    "5th order, odd real roots far apart": (
        [*_pair(100.0, 0.2), *_pair(1e5, 0.1), -1e8],
        [*_pair(1e4, 0.7), *_pair(1e7, 0.7), -30.0],
        1.0,
        np.logspace(0.5, 8.5, 120),
    ),
}


@pytest.mark.parametrize("name", list(KNOWN_SYSTEMS))
def test_fitmagfrd_recovers_known_system(name):
    zeros, poles, gain, omega = KNOWN_SYSTEMS[name]
    magnitude = np.abs(_response(zeros, poles, gain, omega))
    fit = fitmagfrd(omega, magnitude, len(poles))
    _assert_stable_minimum_phase(fit)
    assert fit.max_error_db < 1e-5
    np.testing.assert_allclose(_sorted(fit.zeros_rad_s), _sorted(zeros), rtol=1e-5)
    np.testing.assert_allclose(_sorted(fit.poles_rad_s), _sorted(poles), rtol=1e-5)
    # D(∞) = gain for these biproper systems with equal numbers of poles and zeros.
    assert fit.gain == pytest.approx(gain, rel=1e-5)


@pytest.mark.parametrize("name", list(KNOWN_SYSTEMS))
def test_fit_dscale_selects_true_order_on_exact_data(name):
    zeros, poles, gain, omega = KNOWN_SYSTEMS[name]
    magnitude = np.abs(_response(zeros, poles, gain, omega))
    fit = fit_dscale(omega, magnitude, max_order=5)
    assert fit.order == len(poles)
    _assert_stable_minimum_phase(fit)


def test_fit_dscale_on_noisy_second_order_data_meets_tolerance_at_true_order():
    rng = np.random.default_rng(7)
    omega = np.logspace(-3, 3, 90)
    zeros, poles = [-0.05, -20.0], [-0.5, -2.0]
    noise = np.exp(0.01 * rng.standard_normal(omega.size))  # 1 % multiplicative noise
    magnitude = np.abs(_response(zeros, poles, 1.0, omega)) * noise
    fit = fit_dscale(omega, magnitude, rel_tol=0.05)
    assert fit.order == 2  # orders 0 and 1 miss by far more than 5 %
    assert fit.weighted_max_error_db <= 20 * np.log10(1.05)
    np.testing.assert_allclose(_sorted(fit.poles_rad_s), _sorted(poles), rtol=0.1)
    np.testing.assert_allclose(_sorted(fit.zeros_rad_s), _sorted(zeros), rtol=0.1)


# --- Constant and flat data ------------------------------------------------------------------


def test_order_zero_is_geometric_mean():
    omega = np.logspace(-2, 2, 30)
    magnitude = np.linspace(1.0, 4.0, 30)
    fit = fitmagfrd(omega, magnitude, 0)
    assert fit.order == 0 and fit.system.nstates == 0
    assert fit.gain == pytest.approx(np.exp(np.mean(np.log(magnitude))), rel=1e-12)
    _assert_stable_minimum_phase(fit)


def test_flat_data_gives_order_zero():
    omega = np.logspace(-4, 3, 80)
    flat = np.full(omega.size, 3.7)
    auto = fit_dscale(omega, flat)
    assert auto.order == 0 and auto.gain == pytest.approx(3.7, rel=1e-12)
    forced = fitmagfrd(omega, flat, 3)
    assert forced.order == 0 and forced.gain == pytest.approx(3.7, rel=1e-12)
    assert any("flat" in note for note in forced.notes)
    nearly_flat = 3.7 * (1 + 1e-3 * np.sin(np.arange(omega.size)))
    assert fit_dscale(omega, nearly_flat).order == 0  # 0.1 % is within the default 5 %


# --- Weights ---------------------------------------------------------------------------------


def test_weight_moves_accuracy_to_emphasized_band():
    omega = np.logspace(-3, 3, 100)
    magnitude = np.abs(_response([-0.01, -30.0], [-0.3, -1.0], 1.0, omega))
    low_band = omega < 0.1
    weight = np.where(low_band, 1.0, 1e-3)
    uniform = fitmagfrd(omega, magnitude, 1)
    weighted = fitmagfrd(omega, magnitude, 1, weight=weight)
    err = lambda fit: np.max(np.abs(np.log(fit.fitted_magnitude / magnitude))[low_band])  # noqa: E731
    assert err(weighted) < 0.5 * err(uniform)
    expected = np.max(weight * np.abs(20 * np.log10(weighted.fitted_magnitude / magnitude)))
    assert weighted.weighted_max_error_db == pytest.approx(expected, rel=1e-9)
    _assert_stable_minimum_phase(weighted)


# --- Regularization --------------------------------------------------------------------------


def test_damping_floor_is_enforced_and_reported():
    omega = np.logspace(-2, 2, 60)  # half the ln-spacing is 0.078
    magnitude = np.abs(_response(_pair(1.0, 0.9), _pair(1.0, 0.005), 1.0, omega))
    fit = fitmagfrd(omega, magnitude, 2)
    assert fit.min_damping == pytest.approx(0.5 * np.log(omega[1] / omega[0]), rel=1e-9)
    _assert_stable_minimum_phase(fit)
    assert any("damping floor" in note for note in fit.notes)
    explicit = fitmagfrd(omega, magnitude, 2, min_damping=0.2)
    assert explicit.min_damping == 0.2
    _assert_stable_minimum_phase(explicit)


def test_roots_stay_within_a_decade_of_the_grid():
    omega = np.logspace(-2, 2, 60)
    magnitude = np.abs(_response([-1e-6], [-1e6], 1.0, omega))  # rising +20 dB/dec all along
    fit = fitmagfrd(omega, magnitude, 1)
    _assert_stable_minimum_phase(fit)
    assert abs(fit.zeros_rad_s[0]) == pytest.approx(1e-3, rel=1e-9)
    assert abs(fit.poles_rad_s[0]) == pytest.approx(1e3, rel=1e-9)
    assert any("frequency limit" in note for note in fit.notes)


# --- Property tests --------------------------------------------------------------------------


@st.composite
def _magnitude_data(draw):
    n_points = draw(st.integers(12, 150))
    low = draw(st.floats(-5, 1))
    decades = draw(st.floats(0.5, 8))
    omega = np.logspace(low, low + decades, n_points)
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    kind = draw(st.sampled_from(["random walk", "kinks", "noise", "smooth plus noise"]))
    u = np.linspace(0.0, 1.0, n_points)
    if kind == "random walk":
        log10_mag = np.cumsum(rng.normal(0, draw(st.floats(0.01, 0.5)), n_points))
    elif kind == "kinks":
        knots = rng.uniform(0, 1, 3)
        log10_mag = sum(rng.uniform(-3, 3) * np.maximum(u - k, 0) for k in knots)
    elif kind == "noise":
        log10_mag = rng.normal(0, draw(st.floats(1e-4, 1.0)), n_points)
    else:
        log10_mag = np.tanh(8 * (u - 0.5)) * rng.uniform(-2, 2)
        log10_mag = log10_mag + rng.normal(0, 0.05, n_points)
    log10_mag = log10_mag + draw(st.floats(-6, 6))
    magnitude = 10.0**log10_mag
    order = draw(st.integers(0, min(5, (n_points - 1) // 2)))
    weight = None
    if draw(st.booleans()):
        weight = rng.uniform(0, 1, n_points) ** 2
        weight[rng.integers(n_points)] = 1.0
    return omega, magnitude, order, weight


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_magnitude_data())
def test_fit_is_always_stable_and_minimum_phase(data):
    omega, magnitude, order, weight = data
    fit = fitmagfrd(omega, magnitude, order, weight=weight)
    assert fit.order <= order
    _assert_stable_minimum_phase(fit)
    assert np.isfinite(fit.max_error_db) and fit.rms_error_db <= fit.max_error_db + 1e-12


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_magnitude_data())
def test_fit_dscale_is_always_stable_and_minimum_phase(data):
    omega, magnitude, order, weight = data
    fit = fit_dscale(omega, magnitude, max_order=order, weight=weight)
    assert fit.order <= order
    _assert_stable_minimum_phase(fit)


@settings(max_examples=20, deadline=None)
@given(
    lowest=st.floats(-2.5, -0.5),
    gaps=st.lists(st.floats(0.3, 1.0), min_size=1, max_size=5),
    frequency_scale=st.floats(-2, 2),
    gain=st.floats(-3, 3),
)
def test_recovery_is_invariant_to_frequency_and_gain_scaling(lowest, gaps, frequency_scale, gain):
    # Real roots at least a factor 2 apart (0.3 decade), alternately zeros and poles, kept
    # within 10^±2.5 rad/s, well inside the grid.
    log_roots = lowest + np.cumsum([0.0, *gaps])
    log_roots -= max(0.0, log_roots[-1] - 2.5)
    log_roots = log_roots[: 2 * (log_roots.size // 2)]
    alpha, k = 10.0**frequency_scale, 10.0**gain
    zeros, poles = -(10.0 ** log_roots[0::2]), -(10.0 ** log_roots[1::2])
    omega = np.logspace(-3, 3, 90)
    base = fitmagfrd(omega, np.abs(_response(zeros, poles, 1.0, omega)), zeros.size)
    np.testing.assert_allclose(_sorted(base.poles_rad_s), _sorted(poles), rtol=1e-5)
    np.testing.assert_allclose(_sorted(base.zeros_rad_s), _sorted(zeros), rtol=1e-5)
    scaled_mag = np.abs(_response(alpha * zeros, alpha * poles, k, alpha * omega))
    scaled = fitmagfrd(alpha * omega, scaled_mag, zeros.size)
    np.testing.assert_allclose(
        _sorted(scaled.poles_rad_s), alpha * _sorted(base.poles_rad_s), rtol=1e-5
    )
    np.testing.assert_allclose(
        _sorted(scaled.zeros_rad_s), alpha * _sorted(base.zeros_rad_s), rtol=1e-5
    )
    assert scaled.gain == pytest.approx(k * base.gain, rel=1e-5)


# --- Minimum phase and SB10YD -----------------------------------------------------------------


def test_minimum_phase_matches_analytic_phase():
    # Both systems are flat beyond the grid ends, as the reconstruction assumes; the error is
    # that of piecewise-linear log magnitude, O(h²) in the ln-spacing h.
    errors = []
    for n_points in (100, 400):
        omega = np.logspace(-5, 6, n_points)
        h = _response(_pair(1.0, 0.2), _pair(2.0, 0.75), 1.0, omega)
        phase = minimum_phase_rad(omega, np.abs(h))
        errors.append(np.max(np.abs(phase - np.unwrap(np.angle(h)))))
    assert errors[1] < 0.01
    assert errors[1] < errors[0] / 8  # second-order convergence (16x for 4x the points)
    omega = np.logspace(-5, 6, 400)
    h = _response([-1.0], [-10.0], 1.0, omega)
    np.testing.assert_allclose(minimum_phase_rad(omega, np.abs(h)), np.angle(h), atol=3e-4)


def _sb10yd_fit_log_cost(omega, magnitude, order):
    """Squared log error of SLICOT SB10YD (stable, minimum-phase fit) on the same data."""
    h = magnitude * np.exp(1j * minimum_phase_rad(omega, magnitude))
    a, b, c, d = slycot.sb10yd(0, 1, omega.size, h.real.copy(), h.imag.copy(), omega, order, 0.0)[
        -4:
    ]
    assert np.all(np.linalg.eigvals(a).real < 0)
    response = ct.ss(a, b, c, d)(1j * omega)
    return float(np.sum(np.log(np.abs(response) / magnitude) ** 2))


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("order", [1, 2, 3])
def test_log_error_no_worse_than_slicot_sb10yd(seed, order):
    # SB10YD also seeds one start of the fit; the refinement must not lose what it found.
    rng = np.random.default_rng(seed)
    omega = np.logspace(-3, 3, 80)
    n_true = rng.integers(1, 4)
    zeros, poles = -(10 ** rng.uniform(-2.5, 2.5, n_true)), -(10 ** rng.uniform(-2.5, 2.5, n_true))
    magnitude = np.abs(_response(zeros, poles, 1.0, omega)) * np.exp(0.03 * rng.standard_normal(80))
    fit = fitmagfrd(omega, magnitude, order)
    ours = float(np.sum(np.log(fit.fitted_magnitude / magnitude) ** 2))
    assert ours <= _sb10yd_fit_log_cost(omega, magnitude, order) * (1 + 1e-6)


def test_much_more_accurate_than_sb10yd_on_wide_grid_exact_data():
    omega = np.logspace(-4, 3, 100)
    magnitude = np.abs(_response([-1e-3], [-1.0], 1.0, omega))
    sb10yd_cost = _sb10yd_fit_log_cost(omega, magnitude, 1)
    fit = fitmagfrd(omega, magnitude, 1)
    assert float(np.sum(np.log(fit.fitted_magnitude / magnitude) ** 2)) < 1e-6 * sb10yd_cost


# --- Result object and errors -----------------------------------------------------------------


def test_result_is_frozen():
    omega = np.logspace(-1, 1, 20)
    fit = fitmagfrd(omega, 1 + omega, 1)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fit.order = 3


GOOD_OMEGA = np.logspace(-2, 2, 20)
GOOD_MAG = 1 + GOOD_OMEGA


@pytest.mark.parametrize(
    ("omega", "magnitude", "order", "kwargs"),
    [
        (GOOD_OMEGA, -GOOD_MAG, 1, {}),
        (GOOD_OMEGA, np.where(GOOD_OMEGA > 1, 0.0, GOOD_MAG), 1, {}),
        (GOOD_OMEGA, np.where(GOOD_OMEGA > 1, np.nan, GOOD_MAG), 1, {}),
        (GOOD_OMEGA, GOOD_MAG[:-1], 1, {}),
        (GOOD_OMEGA[::-1], GOOD_MAG, 1, {}),
        (np.r_[GOOD_OMEGA[:5], GOOD_OMEGA[4:]], np.r_[GOOD_MAG[:5], GOOD_MAG[4:]], 1, {}),
        (-GOOD_OMEGA, GOOD_MAG, 1, {}),
        (np.r_[0.0, GOOD_OMEGA[1:]], GOOD_MAG, 1, {}),
        (GOOD_OMEGA, GOOD_MAG, -1, {}),
        (GOOD_OMEGA, GOOD_MAG, 1.5, {}),
        (GOOD_OMEGA, GOOD_MAG, 10, {}),  # needs 21 points
        (GOOD_OMEGA[:1], GOOD_MAG[:1], 0, {}),
        (GOOD_OMEGA.reshape(4, 5), GOOD_MAG.reshape(4, 5), 1, {}),
        (GOOD_OMEGA, GOOD_MAG, 1, {"weight": np.ones(19)}),
        (GOOD_OMEGA, GOOD_MAG, 1, {"weight": -np.ones(20)}),
        (GOOD_OMEGA, GOOD_MAG, 1, {"weight": np.zeros(20)}),
        (GOOD_OMEGA, GOOD_MAG, 1, {"min_damping": 0.0}),
        (GOOD_OMEGA, GOOD_MAG, 1, {"min_damping": 1.5}),
    ],
)
def test_bad_input_raises(omega, magnitude, order, kwargs):
    with pytest.raises(InvalidInputError):
        fitmagfrd(omega, magnitude, order, **kwargs)


@pytest.mark.parametrize(
    "kwargs", [{"max_order": -1}, {"max_order": 10}, {"rel_tol": 0.0}, {"rel_tol": np.nan}]
)
def test_fit_dscale_bad_options_raise(kwargs):
    with pytest.raises(InvalidInputError):
        fit_dscale(GOOD_OMEGA, GOOD_MAG, **kwargs)


def test_a_realization_that_cannot_reach_the_fit_says_so():
    # 13 decades between |D(jω)| and D(∞) (zero pair at 2.9e-3, pole pair at 9,780 rad/s, D(∞)
    # 4.3e8): C (jωI − A)⁻¹B + D(∞) cancels, so no double-precision realization reproduces the
    # low-frequency magnitude better than ε·1e13 ~ 1e-3 (see _assert_realization_accurate).
    omega = np.logspace(np.log10(2.2e-5), np.log10(2.2e3), 100)
    zeros, poles = [*_pair(2.9e-3, 0.5)], [*_pair(9780.0, 0.5)]
    wide = fitmagfrd(omega, np.abs(_response(zeros, poles, 4.3e8, omega)), 2)
    error = np.max(np.abs(np.abs(_evaluate(wide.system, omega)) / wide.fitted_magnitude - 1))
    assert error > 1e-6
    assert any("realization reproduces" in note for note in wide.notes)
    _assert_stable_minimum_phase(wide)
    lead = np.abs(_response(_pair(1.0, 0.5), _pair(3.0, 0.5), 1.0, omega))  # 19 dB in all
    narrow = fitmagfrd(omega, lead, 2)
    assert not any("realization reproduces" in note for note in narrow.notes)
