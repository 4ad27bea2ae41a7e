"""Property tests of mussv (issue 13 B.5): it bounds, never raises, on badly scaled problems.

Truth values: for two 1×1 blocks the condition det(I − M Δ) = 0 reads
1 − m11 δ1 − m22 δ2 + det(M) δ1 δ2 = 0, so δ2 is a Möbius function of δ1 and μ follows in
closed form from the real roots of low-degree polynomials (derived below, checked against a
dense grid in ``test_brute_force_reference_agrees_with_a_grid``); for one repeated real scalar
δI, μ is the largest |real eigenvalue| of M; for one full complex block μ = σ̄(M); for at
most three full complex blocks the D-scaled upper bound equals μ (Packard & Doyle 1993,
Automatica 29(1), §9), so both certified bounds must meet.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from magrobust.synthesis import mu_lmi
from magrobust.synthesis.blocks import parse_blocks
from magrobust.synthesis.mu import mussv

SETTINGS = dict(derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def crandn(rng, *shape):
    return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)


def dims(blocks):
    return sum(b if b else abs(a) for a, b in blocks), sum(abs(a) for a, _ in blocks)


def certified_upper(M, res, rtol=1e-7):
    """M^H Dl^H Dl M + j(M^H g − g^H M) ⪯ upper² Dr^H Dr up to rounding."""
    Dz = res.dl.conj().T @ res.dl
    Dw = res.dr.conj().T @ res.dr
    L = M.conj().T @ Dz @ M
    if res.g is not None:
        L = L + 1j * (M.conj().T @ res.g - res.g.conj().T @ M)
    X = L - res.upper**2 * Dw
    scale = max(np.linalg.norm(L, 2), res.upper**2 * np.linalg.norm(Dw, 2), 1e-300)
    return np.linalg.eigvalsh(0.5 * (X + X.conj().T))[-1] <= rtol * scale


def certified_lower(M, res):
    if res.lower == 0:
        return True
    n = M.shape[0]
    residual = np.linalg.svd(np.eye(n) - M @ res.delta, compute_uv=False)[-1]
    return abs(np.linalg.norm(res.delta, 2) * res.lower - 1.0) < 1e-8 and residual <= 1e-8 * (
        1 + np.linalg.norm(M @ res.delta, 2)
    )


# ------------------------------------------------------------- closed-form reference values


def _real_roots(coefficients):
    coefficients = np.trim_zeros(np.asarray(coefficients, dtype=float), "f")
    if coefficients.size <= 1:
        return np.zeros(0)
    roots = np.roots(coefficients)
    return roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real


def _second(M, delta1):
    """δ2 with det(I − M diag(δ1, δ2)) = 0."""
    m11, m22, det = M[0, 0], M[1, 1], M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]
    with np.errstate(divide="ignore", invalid="ignore"):  # a pole gives inf: no solution
        return (1 - m11 * delta1) / (m22 - det * delta1)


def mu_two_scalars(M, second_real: bool) -> float:
    """μ of a 2×2 M for Δ = diag(δ1, δ2), δ1 real, δ2 real or complex (closed form)."""
    m11, m22 = M[0, 0], M[1, 1]
    det = m11 * m22 - M[0, 1] * M[1, 0]
    candidates = []
    if second_real and np.max(np.abs(np.imag([m11, m22, det]))) > 0:
        # Im[(1 − m11 δ) conj(m22 − det δ)] = 0: a quadratic in the real δ1
        n0, n1 = 1.0 + 0j, -m11
        d0, d1 = np.conj(m22), -np.conj(det)
        quadratic = [np.imag(n1 * d1), np.imag(n0 * d1 + n1 * d0), np.imag(n0 * d0)]
        candidates += list(_real_roots(quadratic))
    else:
        # real (or complex δ2) problem: the minimum of max(|δ1|, |δ2(δ1)|) over real δ1 is at
        # δ2 = 0 (δ1 = 1/m11), at δ1 = 0, where |δ1| = |δ2|, or where |δ2| is stationary.
        if m11 != 0:
            candidates.append(1.0 / m11.real if second_real else 1.0 / m11)
        candidates.append(0.0)
        # δ² |m22 − det δ|² = |1 − m11 δ|²  (quartic in real δ)
        a = np.poly1d([-det, m22])  # m22 − det δ (complex coefficients)
        b = np.poly1d([-m11, 1.0])
        lhs = np.poly1d([1.0, 0.0, 0.0]) * (a * np.poly1d(np.conj(a.coeffs)))
        rhs = b * np.poly1d(np.conj(b.coeffs))
        candidates += list(_real_roots(np.real((lhs - rhs).coeffs)))
        # d/dδ |b|²/|a|² = 0: (|b|²)' |a|² − |b|² (|a|²)' = 0
        aa = a * np.poly1d(np.conj(a.coeffs))
        bb = b * np.poly1d(np.conj(b.coeffs))
        stationary = bb.deriv() * aa - bb * aa.deriv()
        candidates += list(_real_roots(np.real(stationary.coeffs)))
    best = np.inf
    for delta1 in candidates:
        if second_real and abs(np.imag(delta1)) > 0:
            continue
        delta1 = float(np.real(delta1))
        delta2 = _second(M, delta1)
        if not np.isfinite(delta2):
            continue
        if second_real:
            if abs(np.imag(delta2)) > 1e-9 * max(1.0, abs(delta2)):
                continue
            delta2 = np.real(delta2)
        residual = np.linalg.det(np.eye(2) - M @ np.diag([delta1, delta2]))
        if abs(residual) > 1e-8 * (1 + np.abs(M).max() * max(abs(delta1), abs(delta2))) ** 2:
            continue
        best = min(best, max(abs(delta1), abs(delta2)))
    return 0.0 if not np.isfinite(best) else 1.0 / best


def test_brute_force_reference_agrees_with_a_grid():
    """The closed form against a dense grid over δ1 (δ2 solved for), on seeded real M."""
    rng = np.random.default_rng(20)
    for _ in range(20):
        M = rng.standard_normal((2, 2))
        for second_real in (True, False):
            exact = mu_two_scalars(M.astype(complex), second_real)
            grid = np.concatenate([np.linspace(-50, 50, 400001), [1 / M[0, 0]]])
            delta2 = _second(M.astype(complex), grid)
            size = np.maximum(np.abs(grid), np.abs(delta2))
            if second_real:
                size = np.where(np.abs(delta2.imag) < 1e-12, size, np.inf)
            sampled = 1.0 / np.min(size)
            assert sampled <= exact * (1 + 1e-9)  # the closed form is the minimum
            assert sampled == pytest.approx(exact, rel=1e-3)


# ------------------------------------------------------------------ hypothesis strategies


@st.composite
def structures(draw, allow_real=True, max_blocks=4):
    count = draw(st.integers(1, max_blocks))
    blocks = []
    for _ in range(count):
        kind = draw(st.sampled_from(["real", "scalar", "full"] if allow_real else ["full"]))
        size = draw(st.integers(1, 2))
        if kind == "real":
            blocks.append([-size, 0])
        elif kind == "scalar":
            blocks.append([size, 0])
        else:
            blocks.append([size, draw(st.integers(1, 2))])
    return blocks


def _commuting_scaling(blocks, log10_d):
    structure = parse_blocks(blocks)
    d = 10.0 ** np.asarray(log10_d, dtype=float)[: len(blocks)]
    return d[structure.z_block_index()], d[structure.w_block_index()]


# ------------------------------------------------------------------------------ properties


@settings(max_examples=40, **SETTINGS)
@given(
    blocks=structures(),
    seed=st.integers(0, 2**32 - 1),
    log10_d=st.lists(st.floats(-6, 6), min_size=4, max_size=4),
    real_matrix=st.booleans(),
)
def test_bounds_are_ordered_certified_and_invariant_to_commuting_scaling(
    blocks, seed, log10_d, real_matrix
):
    """lower ≤ upper, both certified, and the same for D M D⁻¹ (D = diag(d_i I), d up to 1e±6).

    Stated tolerance: after Osborne balancing the two problems differ by rounding only, but
    the LMI (an interior-point solver) and the local searches stop at slightly different
    points, so the bounds agree to the refinement tolerance (tol = 1e-4) with margin: 1e-2
    relative to the upper bound.
    """
    rng = np.random.default_rng(seed)
    n_z, n_w = dims(blocks)
    M = rng.standard_normal((n_z, n_w)) if real_matrix else crandn(rng, n_z, n_w)
    dz, dw = _commuting_scaling(blocks, log10_d)
    scaled = dz[:, None] * M / dw[None, :]
    first, second = mussv(M, blocks), mussv(scaled, blocks)
    for matrix, res in ((M, first), (scaled, second)):
        assert np.isfinite(res.upper) and 0 <= res.lower <= res.upper
        assert certified_upper(matrix, res)
        assert certified_lower(matrix, res)
    assert second.upper == pytest.approx(first.upper, rel=1e-2)
    assert abs(second.lower - first.lower) <= 1e-2 * first.upper


@settings(max_examples=40, **SETTINGS)
@given(
    seed=st.integers(0, 2**32 - 1),
    second_real=st.booleans(),
    real_matrix=st.booleans(),
    log10_d=st.floats(-6, 6),
)
def test_two_scalar_blocks_match_the_closed_form(seed, second_real, real_matrix, log10_d):
    """Real δ1 with real or complex δ2: lower within 1e-3 of exact μ, upper not below it."""
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((2, 2)) + (0 if real_matrix else 1j * rng.standard_normal((2, 2)))
    M = M.astype(complex)
    exact = mu_two_scalars(M, second_real)
    d = np.array([10.0**log10_d, 1.0])
    blocks = [[-1, 0], [-1, 0] if second_real else [1, 0]]
    res = mussv(d[:, None] * M / d[None, :], blocks)
    assert res.upper >= exact * (1 - 1e-9)
    assert res.lower <= exact * (1 + 1e-9)
    assert res.lower == pytest.approx(exact, rel=1e-3, abs=1e-12)


@settings(max_examples=25, **SETTINGS)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 4))
def test_one_repeated_real_scalar_is_the_real_spectral_radius(seed, n):
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((n, n))
    lam = np.linalg.eigvals(M)
    exact = np.max(np.abs(lam[np.abs(lam.imag) < 1e-12].real), initial=0.0)
    res = mussv(M, [[-n, 0]])
    assert res.upper >= exact * (1 - 1e-9)
    assert res.lower == pytest.approx(exact, rel=1e-3, abs=1e-12)


@settings(max_examples=40, **SETTINGS)
@given(
    blocks=structures(allow_real=False, max_blocks=3),
    seed=st.integers(0, 2**32 - 1),
    log10_d=st.lists(st.floats(-6, 6), min_size=4, max_size=4),
)
def test_complex_structures_where_the_d_bound_is_exact(blocks, seed, log10_d):
    """≤ 3 full complex blocks (1×1 complex scalars among them): both bounds within 1e-3."""
    rng = np.random.default_rng(seed)
    n_z, n_w = dims(blocks)
    dz, dw = _commuting_scaling(blocks, log10_d)
    M = dz[:, None] * crandn(rng, n_z, n_w) / dw[None, :]
    res = mussv(M, blocks)
    assert res.lower <= res.upper <= res.lower * (1 + 1e-3)
    if len(blocks) == 1:
        assert res.upper == pytest.approx(np.linalg.norm(M, 2), rel=1e-9)


def test_nilpotent_matrix_with_two_real_scalars_has_mu_zero():
    """M = [[0, 1], [0, 0]]: det(I − M Δ) = 1 for every diagonal Δ, so μ = 0 (issue 13 B.5)."""
    res = mussv(np.array([[0.0, 1.0], [0.0, 0.0]]), [[-1, 0], [-1, 0]])
    assert res.lower == 0.0
    assert 0.0 <= res.upper <= 1e-9


def test_zero_matrix_gives_zero_bounds_without_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for blocks in ([[1, 1], [1, 1]], [[-1, 0], [2, 2]], [[2, 0], [-1, 0]]):
            n_z, n_w = dims(blocks)
            res = mussv(np.zeros((n_z, n_w)), blocks)
            assert res.lower == 0.0 and 0.0 <= res.upper <= 1e-9


def test_lmi_failure_falls_back_to_the_complex_bound_and_flags_it(monkeypatch):
    """Every SDP failing: the complex D-scaled bound stands in, certified and flagged."""
    rng = np.random.default_rng(21)
    blocks = [[-1, 0], [2, 0], [1, 1]]
    M = crandn(rng, 6, 4, 4)
    normal = mussv(M, blocks)
    assert not np.any(normal.fallback)
    one = mussv(M[0], blocks)
    assert one.fallback is False
    monkeypatch.setattr(mu_lmi.LmiUpperBound, "_solve_sdp", lambda self, *args: None)
    failed = mussv(M, blocks)
    assert np.all(failed.fallback)
    complex_bound = mussv(M, [[1, 0], [2, 0], [1, 1]], method="dscale").upper
    np.testing.assert_allclose(failed.upper, complex_bound, rtol=1e-6)
    assert np.all(failed.upper >= normal.upper * (1 - 1e-9))
    assert np.all(failed.lower <= failed.upper)
    assert all(certified_upper(M[k], _at(failed, k)) for k in range(M.shape[0]))
    assert mussv(M[0], blocks).fallback is True


def _at(res, k):
    """The bounds of frequency k as a one-matrix result (for the certificate check)."""
    from types import SimpleNamespace

    return SimpleNamespace(
        upper=res.upper[k], dl=res.dl[k], dr=res.dr[k], g=None if res.g is None else res.g[k]
    )


def _badly_scaled_case(seed):
    """Random mixed structure and M with rows and columns scaled by 1e±6 (not commuting)."""
    rng = np.random.default_rng(seed)
    blocks = []
    for _ in range(rng.integers(2, 5)):
        kind = rng.integers(0, 3)
        if kind == 0:
            blocks.append([-int(rng.integers(1, 3)), 0])
        elif kind == 1:
            blocks.append([int(rng.integers(1, 3)), 0])
        else:
            blocks.append([int(rng.integers(1, 3)), int(rng.integers(1, 3))])
    if not any(a < 0 for a, _ in blocks):
        blocks[0] = [-1, 0]
    n_z, n_w = dims(blocks)
    M = crandn(rng, n_z, n_w)
    if rng.random() < 0.5:
        M = M.real.astype(complex)
    rows, cols = 10.0 ** rng.uniform(-6, 6, n_z), 10.0 ** rng.uniform(-6, 6, n_w)
    return rows[:, None] * M * cols[None, :], blocks


@pytest.mark.slow
def test_400_badly_scaled_mixed_cases_all_bounded():
    """Issue 13 B.5 found SolverError on 8 of 400 such cases; now every one is bounded."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        fallbacks = 0
        for seed in range(400):
            M, blocks = _badly_scaled_case(seed)
            res = mussv(M, blocks)
            assert np.isfinite(res.upper) and 0 <= res.lower <= res.upper, seed
            assert certified_upper(M, res, rtol=1e-6), seed
            fallbacks += res.fallback
    assert fallbacks <= 40  # measured 4 of the first 120; flagged, never silent
