"""Tests of the IGRF-14 geomagnetic field and the Earth-fixed/inertial frames (magrobust.sim)."""

from __future__ import annotations

import datetime
import hashlib
import re
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from magrobust.errors import InvalidInputError
from magrobust.sim.environment import REFERENCE_RADIUS_M, igrf, igrf_coefficients
from magrobust.sim.environment.frames import (
    EARTH_ROTATION_RATE_RAD_S,
    ecef_to_eci,
    eci_to_ecef,
    gmst_rad,
    julian_date,
)


def _spherical_to_cartesian(r_km, colat_deg, lon_deg):
    t, p = np.radians(colat_deg), np.radians(lon_deg)
    unit_r = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1)
    unit_t = np.stack([np.cos(t) * np.cos(p), np.cos(t) * np.sin(p), -np.sin(t)], axis=-1)
    unit_p = np.stack([-np.sin(p), np.cos(p), np.zeros_like(p)], axis=-1)
    return 1e3 * r_km[:, None] * unit_r, unit_r, unit_t, unit_p


def _random_leo_points(n, seed):
    rng = np.random.default_rng(seed)
    r_km = REFERENCE_RADIUS_M / 1e3 + rng.uniform(200.0, 2000.0, n)
    colat_deg = np.degrees(np.arccos(rng.uniform(-1.0, 1.0, n)))
    lon_deg = rng.uniform(-180.0, 180.0, n)
    return r_km, colat_deg, lon_deg


def _ppigrf_date(epoch):
    """The datetime at which ppigrf's time interpolation uses the same weight as our decimal year.

    ppigrf interpolates linearly in calendar time between 1 January of the 5-year models; IGRF
    (and magrobust) interpolate linearly in the decimal year.  Mapping the weight keeps both on
    exactly the same coefficients, so the comparison tests the field synthesis.
    """
    low = 5 * int(epoch // 5)
    weight = (epoch - low) / 5.0
    start, end = datetime.datetime(low, 1, 1), datetime.datetime(low + 5, 1, 1)
    return start + weight * (end - start)


# Epochs: the paper's DGRF 2005, mid-interval points, and the 2025-2030 secular variation.
@pytest.mark.parametrize("epoch", [2000.0, 2005.0, 2007.5, 2013.3, 2025.0, 2027.0])
@pytest.mark.parametrize("max_degree", [10, 13])
def test_matches_ppigrf_at_random_leo_points(epoch, max_degree):
    """Truth: ppigrf 2.1.0 ``igrf_gc`` (geocentric), same IGRF-14 file; ≤ 0.1 nT (issue 4)."""
    ppigrf = pytest.importorskip("ppigrf", reason="ppigrf is the independent IGRF reference")
    r_km, colat_deg, lon_deg = _random_leo_points(1000, seed=int(epoch * 10) + max_degree)
    b_r, b_t, b_p = ppigrf.igrf_gc(
        r_km, colat_deg, lon_deg, _ppigrf_date(epoch), max_degree=max_degree
    )
    r_E, unit_r, unit_t, unit_p = _spherical_to_cartesian(r_km, colat_deg, lon_deg)
    expected_nT = b_r[0][:, None] * unit_r + b_t[0][:, None] * unit_t + b_p[0][:, None] * unit_p
    got_nT = 1e9 * igrf(r_E, epoch, max_degree=max_degree)
    assert np.max(np.abs(got_nT - expected_nT)) <= 0.1


def test_degree_one_is_the_centred_dipole_of_dgrf_2005():
    """Truth: analytic dipole B = a³/r³ (3 (g·r̂) r̂ − g), g = (g11, h11, g10) of DGRF 2005.

    Coefficients from the IGRF-14 table (DGRF 2005 column): g10 = −29554.63, g11 = −1669.05,
    h11 = 5077.99 nT.
    """
    dipole_nT = np.array([-1669.05, 5077.99, -29554.63])
    r_km, colat_deg, lon_deg = _random_leo_points(200, seed=7)
    r_E, unit_r, _, _ = _spherical_to_cartesian(r_km, colat_deg, lon_deg)
    scale = (REFERENCE_RADIUS_M / np.linalg.norm(r_E, axis=-1)) ** 3
    expected = 1e-9 * scale[:, None] * (3.0 * (unit_r @ dipole_nT)[:, None] * unit_r - dipole_nT)
    np.testing.assert_allclose(igrf(r_E, 2005.0, max_degree=1), expected, rtol=1e-12, atol=0)


def test_surface_magnitude_extremes_match_ppigrf():
    """The surface field's weakest (South Atlantic) and strongest (near the south magnetic
    pole) values over 5000 points, against ppigrf 2.1.0 at the same points, ≤ 0.1 nT."""
    ppigrf = pytest.importorskip("ppigrf", reason="ppigrf is the independent IGRF reference")
    _, colat_deg, lon_deg = _random_leo_points(5000, seed=3)
    r_km = np.full_like(colat_deg, REFERENCE_RADIUS_M / 1e3)
    r_E, _, _, _ = _spherical_to_cartesian(r_km, colat_deg, lon_deg)
    magnitude_nT = 1e9 * np.linalg.norm(igrf(r_E, 2005.0, max_degree=10), axis=-1)
    b_r, b_t, b_p = ppigrf.igrf_gc(r_km, colat_deg, lon_deg, _ppigrf_date(2005.0), max_degree=10)
    expected_nT = np.sqrt(b_r[0] ** 2 + b_t[0] ** 2 + b_p[0] ** 2)
    assert magnitude_nT.min() == pytest.approx(expected_nT.min(), abs=0.1)
    assert magnitude_nT.max() == pytest.approx(expected_nT.max(), abs=0.1)
    assert np.argmin(magnitude_nT) == np.argmin(expected_nT)


@settings(max_examples=50, deadline=None)
@given(
    direction=st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
    radius_m=st.floats(6.5e6, 4.0e7),
    factor=st.floats(1.1, 10.0),
)
def test_degree_one_field_scales_as_inverse_cube(direction, radius_m, factor):
    r_E = radius_m * np.asarray(direction) / np.linalg.norm(direction)
    near, far = igrf(r_E, 2005.0, max_degree=1), igrf(factor * r_E, 2005.0, max_degree=1)
    expected = near / factor**3
    # Round-off is relative to the vector's length, not to a component that may nearly cancel.
    np.testing.assert_allclose(far, expected, rtol=0, atol=1e-12 * np.linalg.norm(expected))


def test_high_degrees_fade_with_altitude():
    """Terms of degree n decay as r^-(n+2): the non-dipole share shrinks with distance."""
    r_km, colat_deg, lon_deg = _random_leo_points(500, seed=11)
    _, unit_r, _, _ = _spherical_to_cartesian(r_km, colat_deg, lon_deg)
    shares = []
    for radius in (7.0e6, 2.0e7, 6.0e7):
        full, dipole = igrf(radius * unit_r, 2005.0), igrf(radius * unit_r, 2005.0, max_degree=1)
        shares.append(
            np.max(np.linalg.norm(full - dipole, axis=-1) / np.linalg.norm(dipole, axis=-1))
        )
    assert shares[0] > shares[1] > shares[2]
    assert shares[2] < 0.15


def test_field_is_divergence_and_curl_free():
    """B = −∇V with V harmonic: central differences of B give ∇·B ≈ 0 and ∇×B ≈ 0."""
    r_km, colat_deg, lon_deg = _random_leo_points(50, seed=5)
    r_E, _, _, _ = _spherical_to_cartesian(r_km, colat_deg, lon_deg)
    step = 10.0
    jac = np.empty((r_E.shape[0], 3, 3))  # jac[:, i, j] = ∂B_i/∂x_j
    for j in range(3):
        offset = np.zeros(3)
        offset[j] = step
        jac[:, :, j] = (igrf(r_E + offset, 2005.0) - igrf(r_E - offset, 2005.0)) / (2 * step)
    scale = np.max(np.abs(jac), axis=(1, 2))
    divergence = np.trace(jac, axis1=1, axis2=2)
    curl_asym = jac - np.swapaxes(jac, 1, 2)
    assert np.max(np.abs(divergence) / scale) < 1e-6
    assert np.max(np.max(np.abs(curl_asym), axis=(1, 2)) / scale) < 1e-6


@pytest.mark.parametrize("z_sign", [1.0, -1.0])
def test_field_on_the_polar_axis_is_the_limit_of_nearby_points(z_sign):
    on_axis = np.array([0.0, 0.0, z_sign * 7.0e6])
    nearby = on_axis + np.array([[1e-6, 0.0, 0.0], [0.0, 1e-6, 0.0], [-1e-6, -1e-6, 0.0]])
    b_axis = igrf(on_axis, 2005.0, max_degree=13)
    assert np.all(np.isfinite(b_axis))
    np.testing.assert_allclose(
        igrf(nearby, 2005.0, max_degree=13), np.tile(b_axis, (3, 1)), rtol=1e-9
    )


def test_vectorized_shapes_match_pointwise_evaluation():
    rng = np.random.default_rng(2)
    r_E = rng.normal(size=(2, 4, 3))
    r_E *= 7.0e6 / np.linalg.norm(r_E, axis=-1, keepdims=True)
    batch = igrf(r_E, 2005.0)
    assert batch.shape == (2, 4, 3)
    single = np.array([[igrf(r_E[i, j], 2005.0) for j in range(4)] for i in range(2)])
    assert single.shape == (2, 4, 3)
    np.testing.assert_allclose(batch, single, rtol=1e-13, atol=0)


def test_secular_variation_is_linear_between_models():
    """IGRF's time dependence: midway between DGRF 2005 and DGRF 2010 the field is their mean."""
    r_km, colat_deg, lon_deg = _random_leo_points(100, seed=9)
    r_E, _, _, _ = _spherical_to_cartesian(r_km, colat_deg, lon_deg)
    mean = 0.5 * (igrf(r_E, 2005.0) + igrf(r_E, 2010.0))
    np.testing.assert_allclose(igrf(r_E, 2007.5), mean, rtol=1e-12, atol=1e-18)
    assert np.max(np.abs(igrf(r_E, 2010.0) - igrf(r_E, 2005.0))) > 1e-7  # the field does drift


def test_shipped_coefficient_file_is_the_one_in_provenance():
    """The shipped .shc file is byte-identical to the one whose sha256 PROVENANCE.md records."""
    data = resources.files("magrobust.sim.environment").joinpath("data")
    provenance = data.joinpath("PROVENANCE.md").read_text(encoding="utf-8")
    recorded = re.search(r"sha256 `([0-9a-f]{64})`", provenance).group(1)
    assert hashlib.sha256(data.joinpath("IGRF14.shc").read_bytes()).hexdigest() == recorded


def test_shipped_coefficients_cover_igrf14():
    coeffs = igrf_coefficients()
    assert coeffs.epochs[0] == 1900.0 and coeffs.epochs[-1] == 2030.0
    assert coeffs.max_degree == 13
    assert coeffs.g_nT.shape == (27, 104)
    assert np.all(np.isfinite(igrf([7e6, 0.0, 0.0], 2030.0)))  # the range end is valid


@pytest.mark.parametrize(
    ("r_E", "epoch", "max_degree"),
    [
        ([7e6, 0.0, np.nan], 2005.0, 10),
        ([7e6, np.inf, 0.0], 2005.0, 10),
        ([7e6, 0.0], 2005.0, 10),
        (7e6, 2005.0, 10),
        ([0.0, 0.0, 0.0], 2005.0, 10),
        ([7e6, 0.0, 0.0], 1899.9, 10),
        ([7e6, 0.0, 0.0], 2030.1, 10),
        ([7e6, 0.0, 0.0], np.nan, 10),
        ([7e6, 0.0, 0.0], [2005.0, 2006.0], 10),
        ([7e6, 0.0, 0.0], 2005.0, 0),
        ([7e6, 0.0, 0.0], 2005.0, 14),
        ([7e6, 0.0, 0.0], 2005.0, 10.0),
    ],
)
def test_bad_input_raises(r_E, epoch, max_degree):
    with pytest.raises(InvalidInputError):
        igrf(r_E, epoch, max_degree=max_degree)


# ---------------------------------------------------------------------------------- frames


def test_gmst_at_j2000():
    """Truth: IAU 1982 GMST at J2000.0 (2000-01-01 12:00 UT1) = 280.46061837°.

    Source: Vallado, Fundamentals of Astrodynamics and Applications, 4th ed. (2013), sec. 3.5.
    """
    j2000 = 2000.0 + 0.5 / 366.0
    assert julian_date(j2000) == pytest.approx(2451545.0, abs=1e-9)
    assert np.degrees(gmst_rad(j2000)) == pytest.approx(280.46061837, abs=5e-9)


def test_gmst_vallado_example_3_5():
    """Truth: Vallado, Fundamentals of Astrodynamics, Example 3-5: 1992-08-20 12:14 UT1,
    JD 2448855.009722, GMST 152.578788°."""
    epoch = 1992.0 + (232.0 + (12.0 + 14.0 / 60.0) / 24.0) / 366.0
    assert julian_date(epoch) == pytest.approx(2448855.009722, abs=5e-7)
    assert np.degrees(gmst_rad(epoch)) == pytest.approx(152.578788, abs=5e-7)


def test_gmst_advances_at_the_sidereal_rate():
    """Truth: the IAU 1982 sidereal rate ω⊕ = 7.2921158553e-5 rad/s (Vallado)."""
    assert pytest.approx(7.2921158553e-5, abs=1e-15) == EARTH_ROTATION_RATE_RAD_S
    t_s = np.array([0.0, 60.0])
    advance = np.diff(np.unwrap(gmst_rad(2005.0, t_s)))[0]
    assert advance / 60.0 == pytest.approx(EARTH_ROTATION_RATE_RAD_S, rel=1e-9)


def test_greenwich_axis_points_at_gmst_in_inertial_frame():
    theta = gmst_rad(2005.0, 1234.5)
    x_N = ecef_to_eci([1.0, 0.0, 0.0], 2005.0, 1234.5)
    np.testing.assert_allclose(x_N, [np.cos(theta), np.sin(theta), 0.0], atol=1e-15)


@settings(max_examples=50, deadline=None)
@given(
    vector=st.tuples(*[st.floats(-1e7, 1e7)] * 3),
    epoch=st.floats(1950.0, 2100.0),
    t_s=st.floats(0.0, 1e6),
)
def test_frame_round_trip_and_length(vector, epoch, t_s):
    r_N = ecef_to_eci(vector, epoch, t_s)
    np.testing.assert_allclose(eci_to_ecef(r_N, epoch, t_s), vector, rtol=0, atol=1e-8)
    assert np.linalg.norm(r_N) == pytest.approx(np.linalg.norm(vector), rel=1e-14, abs=1e-8)


def test_frames_broadcast_one_time_per_vector():
    r_E = np.tile([7e6, 0.0, 0.0], (4, 1))
    t_s = np.arange(4) * 100.0
    r_N = ecef_to_eci(r_E, 2005.0, t_s)
    assert r_N.shape == (4, 3)
    np.testing.assert_allclose(r_N[2], ecef_to_eci(r_E[2], 2005.0, 200.0), rtol=1e-15)


@pytest.mark.parametrize(
    ("r", "epoch", "t_s"),
    [
        ([1.0, 2.0], 2005.0, 0.0),
        ([1.0, np.nan, 0.0], 2005.0, 0.0),
        ([1.0, 0.0, 0.0], np.inf, 0.0),
        ([1.0, 0.0, 0.0], 2005.0, np.nan),
    ],
)
def test_frames_bad_input_raises(r, epoch, t_s):
    with pytest.raises(InvalidInputError):
        ecef_to_eci(r, epoch, t_s)


def _declination_deg(lat_deg, lon_deg, epoch):
    """Declination at sea level on the WGS 84 ellipsoid, as NOAA's calculator reports it."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    phi, lam = np.radians(lat_deg), np.radians(lon_deg)
    n = a / np.sqrt(1 - e2 * np.sin(phi) ** 2)
    r_E = n * np.array(
        [np.cos(phi) * np.cos(lam), np.cos(phi) * np.sin(lam), (1 - e2) * np.sin(phi)]
    )
    B = igrf(r_E, epoch, max_degree=13)
    north = np.array([-np.sin(phi) * np.cos(lam), -np.sin(phi) * np.sin(lam), np.cos(phi)])
    east = np.array([-np.sin(lam), np.cos(lam), 0.0])
    return np.degrees(np.arctan2(B @ east, B @ north))


@pytest.mark.parametrize(
    ("epoch", "declination_deg"),
    [
        (1990 + 287 / 365, 22.36),  # 1990-10-15
        (2007 + 287 / 365, 21.80),  # 2007-10-15
    ],
)
def test_declination_matches_the_noaa_calculator_at_definitive_epochs(epoch, declination_deg):
    # NOAA NCEI online IGRF calculator, 45° S 90° W, sea level, as recorded in the test suite
    # of the `demag` package (tests of its NOAA_IGRF provider), printed to 0.01°.  Only
    # epochs covered by definitive models (DGRF 1990/1995, 2005/2010, identical in every
    # IGRF generation since) are compared: the same suite's 2015-10-15 values came from
    # IGRF-12's provisional 2015 model and differ from IGRF-14 by up to 0.05° (0.23° at the
    # pole), as expected from the later definitive model.
    assert _declination_deg(-45.0, -90.0, epoch) == pytest.approx(declination_deg, abs=0.01)
