"""Tests of the orbit truth model: elements, perturbations, ephemerides, Cowell propagation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from magrobust.errors import InvalidInputError, SolverError
from magrobust.sim.orbit import (
    CHEN2009_ORBIT,
    MU_EARTH_M3_S2,
    R_EARTH_M,
    cartesian_to_elements,
    elements_to_cartesian,
    moon_position_N,
    propagate_orbit,
    sun_position_N,
)
from magrobust.sim.orbit.perturbations import (
    AU_M,
    J2,
    JD_J2000,
    MU_MOON_M3_S2,
    MU_SUN_M3_S2,
    OBLIQUITY_J2000_DEG,
    atmospheric_density,
    drag_acceleration,
    julian_date_from_decimal_year,
    third_body_acceleration,
    zonal_acceleration,
    zonal_potential,
)
from magrobust.sim.orbit.propagate import _make_rhs

MU = MU_EARTH_M3_S2


def _period(a_m):
    return 2 * math.pi * math.sqrt(a_m**3 / MU)


def _centuries(jd):
    return (jd - JD_J2000) / 36525.0


def _ecliptic_of_date(pos_N, centuries):
    """Ecliptic longitude (of date: + 1.3972° T general precession), latitude (deg), distance."""
    eps = math.radians(OBLIQUITY_J2000_DEG)
    rot = np.array(
        [[1, 0, 0], [0, math.cos(eps), math.sin(eps)], [0, -math.sin(eps), math.cos(eps)]]
    )
    x, y, z = rot @ pos_N
    dist = math.sqrt(x * x + y * y + z * z)
    lon = (math.degrees(math.atan2(y, x)) + 1.3972 * centuries) % 360
    return lon, math.degrees(math.asin(z / dist)), dist


# --- elements ------------------------------------------------------------------------------


def test_vallado_example_2_6_coe2rv():
    # Vallado, Fundamentals of Astrodynamics and Applications, 4th ed., Example 2-6 (COE2RV):
    # p = 11067.790 km, e = 0.83285, i = 87.87°, Ω = 227.89°, ω = 53.38°, ν = 92.335° gives
    # r = [6525.344, 6861.535, 6449.125] km, v = [4.902276, 5.533124, −1.975709] km/s.  The
    # printed elements are rounded (ν to 5e-4° alone moves r by ~80 m at 9,400 km), so the
    # tolerance is 100 m and 0.1 m/s, not the printed 1 m of the state.
    p, e = 11067.790e3, 0.83285
    state = elements_to_cartesian(p / (1 - e * e), e, 87.87, 227.89, 53.38, 92.335)
    np.testing.assert_allclose(state.r_N, [6525.344e3, 6861.535e3, 6449.125e3], atol=100.0)
    np.testing.assert_allclose(state.v_N, [4902.276, 5533.124, -1975.709], atol=0.1)


@settings(max_examples=200, deadline=None)
@given(
    a=st.floats(6.6e6, 4.5e7),
    e=st.floats(1e-6, 0.9),
    i=st.floats(0.01, 179.99),
    raan=st.floats(0, 359.99),
    argp=st.floats(0, 359.99),
    nu=st.floats(0, 359.99),
)
def test_elements_cartesian_round_trip(a, e, i, raan, argp, nu):
    # Property: COE → RV → COE → RV reproduces the Cartesian state (the element angles can
    # wrap, the state cannot) to 1e-9 relative.
    s1 = elements_to_cartesian(a, e, i, raan, argp, nu)
    el = cartesian_to_elements(s1.r_N, s1.v_N)
    s2 = elements_to_cartesian(el.a_m, el.e, el.i_deg, el.raan_deg, el.argp_deg, el.nu_deg)
    np.testing.assert_allclose(s2.r_N, s1.r_N, atol=1e-9 * np.linalg.norm(s1.r_N))
    np.testing.assert_allclose(s2.v_N, s1.v_N, atol=1e-9 * np.linalg.norm(s1.v_N))
    assert el.a_m == pytest.approx(a, rel=1e-9)
    assert el.i_deg == pytest.approx(i, abs=1e-7)
    assert (el.raan_deg - raan + 180) % 360 - 180 == pytest.approx(0, abs=1e-7)


def test_elements_reject_hyperbolic():
    with pytest.raises(InvalidInputError, match="0 <= e < 1"):
        elements_to_cartesian(7e6, 1.2, 10, 0, 0, 0)


# --- gravity and drag ----------------------------------------------------------------------


def test_zonal_acceleration_is_minus_gradient_of_potential():
    # Independent check of the Cartesian J2–J4 formulas: central differences of the Legendre
    # potential (truncation error ~h² U''' ≈ 1e-11 m/s² for h = 1 m).
    rng = np.random.default_rng(4)
    for _ in range(20):
        direction = rng.normal(size=3)
        r = (R_EARTH_M + rng.uniform(2e5, 2e6)) * direction / np.linalg.norm(direction)
        grad = np.zeros(3)
        for k in range(3):
            dr = np.zeros(3)
            dr[k] = 1.0
            grad[k] = (zonal_potential(r + dr) - zonal_potential(r - dr)) / 2.0
        np.testing.assert_allclose(zonal_acceleration(r), -grad, rtol=0, atol=1e-9)


def test_density_table_values():
    # Vallado (4th ed.) Table 8-4: ρ0 at the base altitudes 300 km and 400 km.
    assert atmospheric_density(300e3) == pytest.approx(2.418e-11, rel=1e-12)
    assert atmospheric_density(400e3) == pytest.approx(3.725e-12, rel=1e-12)
    # Within a band: ρ(350 km) = 2.418e-11 exp(−50/53.628) from the 300 km row.
    assert atmospheric_density(349.999e3) == pytest.approx(
        2.418e-11 * math.exp(-49.999 / 53.628), rel=1e-12
    )


def test_rhs_matches_vectorized_models():
    # The float-only right-hand side must agree with the NumPy models of perturbations.py.
    t_end = 5000.0
    tc0 = _centuries(julian_date_from_decimal_year(2005.0))
    ballistic = 2.2 * 0.25 / 30.0
    rhs = _make_rhs(("J2", "J3", "J4", "drag", "sun", "moon"), ballistic, t_end, tc0)
    state = elements_to_cartesian(6743.14e3, 0.0126, 40, 90, 55, 35)
    t = 1200.0  # an ephemeris grid node, so the interpolation is exact there
    r, v = state.r_N, state.v_N
    tc = tc0 + t / 86400 / 36525
    expected = (
        -MU * r / np.linalg.norm(r) ** 3
        + zonal_acceleration(r)
        + drag_acceleration(r, v, ballistic)
        + third_body_acceleration(r, sun_position_N(tc), MU_SUN_M3_S2)
        + third_body_acceleration(r, moon_position_N(tc), MU_MOON_M3_S2)
    )
    dy = rhs(t, np.concatenate([r, v]))
    np.testing.assert_allclose(dy[:3], v)
    np.testing.assert_allclose(dy[3:], expected, rtol=0, atol=1e-13)


# --- ephemerides ---------------------------------------------------------------------------


def test_julian_date_of_decimal_year():
    # Meeus, Astronomical Algorithms, ch. 7: JD 2451544.5 = 2000 Jan 1.0; 2005 Jan 1.0 =
    # JD 2453371.5 (USNO Julian date converter).
    assert julian_date_from_decimal_year(2000.0) == 2451544.5
    assert julian_date_from_decimal_year(2005.0) == 2453371.5
    assert julian_date_from_decimal_year(2005.5) == 2453371.5 + 365 / 2


def test_sun_meeus_example_25a():
    # Meeus, Astronomical Algorithms (2nd ed.), Example 25.a, 1992 Oct 13.0 TD (JD 2448908.5):
    # apparent longitude 199.90988°, R = 0.99766 AU.  The truncated series of Montenbruck &
    # Gill §3.3.2 (no planetary terms) gives 199.9326° here, 1.4′ off; the tolerance is 3′,
    # the few-arcminute level of that low-precision theory.  R to the series' truncation
    # (the smallest kept distance term is 2e-4 AU).
    tc = _centuries(2448908.5)
    lon, lat, dist = _ecliptic_of_date(sun_position_N(tc), tc)
    assert lon == pytest.approx(199.90988, abs=0.05)
    assert lat == pytest.approx(0.0, abs=1e-12)
    assert dist / AU_M == pytest.approx(0.99766, abs=2e-4)


def test_sun_declination_at_2005_june_solstice():
    # Astronomical Almanac 2005 / USNO: June solstice 2005 June 21 06:46 UT; the Sun's
    # declination then equals the obliquity, 23.44° (printed to 0.01°).
    jd = 2453542.5 + (6 + 46 / 60) / 24
    s = sun_position_N(_centuries(jd))
    dec = math.degrees(math.asin(s[2] / np.linalg.norm(s)))
    assert dec == pytest.approx(23.44, abs=0.01)


def test_moon_meeus_example_47a():
    # Meeus, Astronomical Algorithms (2nd ed.), Example 47.a, 1992 Apr 12.0 TD (JD 2448724.5):
    # λ = 133.162655°, β = −3.229126°, Δ = 368409.7 km.  Tolerances from the truncated series'
    # accuracy (Montenbruck & Gill §3.3.2: a few arcminutes; distance terms below 150 km dropped).
    tc = _centuries(2448724.5)
    lon, lat, dist = _ecliptic_of_date(moon_position_N(tc), tc)
    assert lon == pytest.approx(133.162655, abs=0.05)
    assert lat == pytest.approx(-3.229126, abs=0.05)
    assert dist / 1e3 == pytest.approx(368409.7, abs=300)


def test_ephemerides_vectorized():
    tc = np.linspace(0.0, 0.1, 7)
    np.testing.assert_allclose(sun_position_N(tc)[3], sun_position_N(tc[3]))
    np.testing.assert_allclose(moon_position_N(tc)[5], moon_position_N(tc[5]))


# --- propagation ---------------------------------------------------------------------------


def test_two_body_conserves_energy_and_angular_momentum():
    # Two-body invariants over 10 orbits of the paper's orbit at the default DOP853 tolerances.
    period = _period(CHEN2009_ORBIT["a_m"])
    res = propagate_orbit(CHEN2009_ORBIT, np.linspace(0, 10 * period, 2001), perturbations=())
    energy = 0.5 * np.sum(res.v_N**2, axis=1) - MU / np.linalg.norm(res.r_N, axis=1)
    h = np.cross(res.r_N, res.v_N)
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-9
    assert np.max(np.linalg.norm(h - h[0], axis=1)) / np.linalg.norm(h[0]) < 1e-9


def test_initial_state_matches_elements():
    res = propagate_orbit(CHEN2009_ORBIT, [0.0, 10.0])
    state = elements_to_cartesian(6743.14e3, 0.0126, 40.0, 90.0, 55.0, 35.0)
    np.testing.assert_array_equal(res.r_N[0], state.r_N)
    np.testing.assert_array_equal(res.v_N[0], state.v_N)
    assert res.r_N.shape == (2, 3) and res.v_N.shape == (2, 3)
    assert res.perturbations == ("J2", "J3", "J4", "drag", "sun", "moon")


def _secular_rates(res, period):
    """Secular node and perigee rates (rad/s) of a sampled orbit, vectorized.

    The node comes from h; the eccentricity vector is resolved in the node frame and
    averaged over a sliding window of one orbital period, which removes the once- and
    twice-per-revolution short-period J2 terms (for small e they swing ω by ~J2/e, degrees);
    the rates are least-squares slopes.
    """
    h = np.cross(res.r_N, res.v_N)
    raan = np.unwrap(np.arctan2(h[:, 0], -h[:, 1]))
    speed2 = np.sum(res.v_N**2, axis=1)[:, None]
    r = np.linalg.norm(res.r_N, axis=1)[:, None]
    rv = np.sum(res.r_N * res.v_N, axis=1)[:, None]
    e_vec = ((speed2 - MU / r) * res.r_N - rv * res.v_N) / MU
    node = np.stack([np.cos(raan), np.sin(raan), np.zeros_like(raan)], axis=1)
    h_hat = h / np.linalg.norm(h, axis=1)[:, None]
    window = np.ones(round(period / (res.t[1] - res.t[0])))
    window /= window.size
    e_node = np.convolve(np.sum(node * e_vec, axis=1), window, "valid")
    e_normal = np.convolve(np.sum(np.cross(node, e_vec) * h_hat, axis=1), window, "valid")
    t_mid = np.convolve(res.t, window, "valid")
    argp = np.unwrap(np.arctan2(e_normal, e_node))
    return np.polyfit(res.t, raan, 1)[0], np.polyfit(t_mid, argp, 1)[0]


def _j2_rates(a, e, i_deg):
    # Vallado (4th ed.) §9.6, secular J2 rates: dΩ/dt = −3/2 n J2 (R/p)² cos i,
    # dω/dt = 3/4 n J2 (R/p)² (4 − 5 sin² i).
    n = math.sqrt(MU / a**3)
    k = n * J2 * (R_EARTH_M / (a * (1 - e * e))) ** 2
    i = math.radians(i_deg)
    return -1.5 * k * math.cos(i), 0.75 * k * (4 - 5 * math.sin(i) ** 2)


def test_j2_secular_rates_of_paper_orbit():
    # Numerical J2-only propagation of the paper's orbit over one day vs the analytic secular
    # rates: node ≤ 0.5 %, perigee ≤ 1 % (issue 4); osculating-vs-mean a, e, i are O(J2).
    res = propagate_orbit(CHEN2009_ORBIT, np.arange(0.0, 86400.1, 10.0), perturbations=("J2",))
    node_rate, perigee_rate = _secular_rates(res, _period(6743.14e3))
    expected_node, expected_perigee = _j2_rates(6743.14e3, 0.0126, 40.0)
    assert node_rate == pytest.approx(expected_node, rel=5e-3)
    assert perigee_rate == pytest.approx(expected_perigee, rel=1e-2)


def test_j2_secular_rates_eccentric_orbit():
    # Same check on an e = 0.1, a = 7500 km orbit, where the perigee is well defined.
    orbit = dict(CHEN2009_ORBIT, a_m=7500e3, e=0.1)
    res = propagate_orbit(orbit, np.arange(0.0, 86400.1, 10.0), perturbations=("J2",))
    node_rate, perigee_rate = _secular_rates(res, _period(7500e3))
    expected_node, expected_perigee = _j2_rates(7500e3, 0.1, 40.0)
    assert node_rate == pytest.approx(expected_node, rel=5e-3)
    assert perigee_rate == pytest.approx(expected_perigee, rel=1e-2)


def test_drag_decays_circular_orbit_at_analytic_rate():
    # Circular equatorial orbit at 400 km, drag only: energy falls monotonically, and the
    # semi-major axis decays at da/dt = −ρ (Cd A/m) √(μ a) (1 − ω⊕ a / v)², the circular-orbit
    # result of Vallado (4th ed.) §9.6 (King-Hele) with the co-rotating atmosphere;
    # ρ is nearly constant over 6 h (Δa ≈ 80 m ≪ H = 58.5 km), so 1 % is ample.
    a0 = R_EARTH_M + 400e3
    orbit = {"a_m": a0, "e": 0.0, "i_deg": 0.0, "raan_deg": 0.0, "argp_deg": 0.0}
    orbit |= {"nu_deg": 0.0, "epoch": 2005.0}
    t = np.arange(0.0, 6 * 3600.1, 60.0)
    res = propagate_orbit(orbit, t, perturbations=("drag",), mass_kg=30, area_m2=0.25, cd=2.2)
    energy = 0.5 * np.sum(res.v_N**2, axis=1) - MU / np.linalg.norm(res.r_N, axis=1)
    assert np.all(np.diff(energy) < 0)
    a = -MU / (2 * energy)
    v = math.sqrt(MU / a0)
    rate = -3.725e-12 * (2.2 * 0.25 / 30) * math.sqrt(MU * a0) * (1 - 7.292115e-5 * a0 / v) ** 2
    assert (a[-1] - a[0]) / t[-1] == pytest.approx(rate, rel=1e-2)


def test_all_perturbations_keep_the_analytic_j2_node_rate():
    # With J3, J4, drag, Sun and Moon added, the node still regresses at Vallado's secular J2
    # rate (§9.6) to the same 0.5 %: J4's own node rate is ~J4/J2 (R/p)² ≈ 1e-3 of J2's and
    # the third bodies' ~1e-4 at this altitude, so a perturbation wired with a wrong sign or
    # a factor 10 shows as a larger departure (J2's rate itself is -4.9°/day).
    res = propagate_orbit(CHEN2009_ORBIT, np.arange(0.0, 86400.1, 10.0))
    node_rate, _ = _secular_rates(res, _period(6743.14e3))
    expected_node, _ = _j2_rates(6743.14e3, 0.0126, 40.0)
    assert node_rate == pytest.approx(expected_node, rel=5e-3)


def test_reentry_stops_with_solver_error():
    # Perigee at 90 km altitude: drag (ρ ≈ 3e-6 kg/m³ there) brings the orbit below 80 km
    # within a few revolutions, which must stop the run rather than integrate into the Earth.
    orbit = dict(CHEN2009_ORBIT, a_m=7000e3, e=1 - (R_EARTH_M + 90e3) / 7000e3)
    with pytest.raises(SolverError, match="re-entered"):
        propagate_orbit(orbit, np.linspace(0.0, 86400.0, 10))


# --- bad input -----------------------------------------------------------------------------


@pytest.mark.parametrize("key", ["a_m", "e", "i_deg", "raan_deg", "argp_deg", "nu_deg", "epoch"])
def test_missing_element_key(key):
    orbit = {k: v for k, v in CHEN2009_ORBIT.items() if k != key}
    with pytest.raises(InvalidInputError, match=key):
        propagate_orbit(orbit, [0.0, 1.0])


@pytest.mark.parametrize(
    ("change", "key"),
    [({"e": 1.0}, "'e'"), ({"e": -0.1}, "'e'"), ({"a_m": 6000e3}, "'a_m'"),
     ({"a_m": 6700e3, "e": 0.05}, "'a_m'"), ({"i_deg": float("nan")}, "'i_deg'")],
)  # fmt: skip
def test_bad_element_values(change, key):
    with pytest.raises(InvalidInputError, match=key):
        propagate_orbit(dict(CHEN2009_ORBIT, **change), [0.0, 1.0])


def test_unknown_perturbation():
    with pytest.raises(InvalidInputError, match="'J5'"):
        propagate_orbit(CHEN2009_ORBIT, [0.0, 1.0], perturbations=("J2", "J5"))


@pytest.mark.parametrize("t", [[0.0, 2.0, 1.0], [0.0, 1.0, 1.0], [-1.0, 1.0], [], [[0.0, 1.0]]])
def test_bad_times(t):
    with pytest.raises(InvalidInputError, match="t must"):
        propagate_orbit(CHEN2009_ORBIT, t)


@pytest.mark.parametrize("key", ["mass_kg", "area_m2", "cd"])
def test_bad_ballistic_data(key):
    with pytest.raises(InvalidInputError, match=key):
        propagate_orbit(CHEN2009_ORBIT, [0.0, 1.0], **{key: 0.0})
