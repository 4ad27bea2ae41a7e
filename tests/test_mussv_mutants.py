"""Fast, sharp tests of mussv's parts (the mutation runs of synthesis/mu*.py use them).

Each test runs in well under a second on one or a few small matrices and checks the code
against a value it does not compute itself:

* σ̄ and eigenvalues from LAPACK (numpy) for the closed forms μ = σ̄(M) (one full block) and
  μ = ρ(M) (one repeated complex scalar), μ = max |real λ| (one repeated real scalar);
* the exactness of the D-scaled bound for 2S + F ≤ 3 (Packard & Doyle 1993, Automatica 29(1),
  §9): the certified lower bound, whose Δ is checked, must meet the certified upper bound;
* the rank-one real-μ formula (Young 1994; Chen, Fan & Nett 1994) and the two-scalar closed
  form of tests/test_mussv_properties.py (checked there against a dense grid);
* the SLICOT AB13MD documentation example (SLICOT-Reference examples/AB13MD.res);
* finite differences for gradients, and the first-order optimality (balance) condition for
  Osborne balancing.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_mussv import (
    assert_delta_certifies,
    assert_upper_certified,
    rank_one_real_mu,
    slicot_ab13md_example,
)
from test_mussv_properties import mu_two_scalars

from magrobust.errors import InvalidInputError
from magrobust.synthesis import mu_lmi, mu_lower, mu_upper
from magrobust.synthesis.blocks import parse_blocks
from magrobust.synthesis.mu import mussv, scalar_dscale_upper


def crandn(rng, *shape):
    return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)


def dims(blocks):
    return sum(b if b else abs(a) for a, b in blocks), sum(abs(a) for a, _ in blocks)


def _at(res, k):
    """Frequency k of a stacked result, as a one-matrix result for the certificate checks."""
    from types import SimpleNamespace

    pick = {}
    for name in ("upper", "lower", "dl", "dr", "g", "delta", "d_blocks"):
        value = getattr(res, name)
        pick[name] = None if value is None else value[k]
    return SimpleNamespace(**pick)


# ------------------------------------------------------------------------ mussv: messages


def test_bad_options_name_the_problem():
    with pytest.raises(InvalidInputError) as err:
        mussv(np.ones((1, 1)), [[1, 1]], method="fast")
    assert str(err.value) == "method must be one of ('auto', 'dscale', 'lmi'), got 'fast'."
    for tol in (0, 1, -0.5, float("nan"), "1e-3", [1e-3]):
        with pytest.raises(InvalidInputError) as err:
            mussv(np.ones((1, 1)), [[1, 1]], tol=tol)
        assert str(err.value) == f"tol must be a number in (0, 1), got {tol!r}."
    with pytest.raises(InvalidInputError) as err:
        scalar_dscale_upper(np.ones((2, 2)), [[1, 1], [1, 1]], d0=[1.0, 0.0])
    assert str(err.value) == "d0 must contain finite positive scalings."
    with pytest.raises(InvalidInputError, match="d0"):
        scalar_dscale_upper(np.ones((2, 2)), [[1, 1], [1, 1]], d0=[1.0, np.inf])
    # Tolerances just inside (0, 1) are accepted.
    assert mussv(np.ones((1, 1)), [[1, 1]], tol=0.999).upper == pytest.approx(1.0)


def test_single_matrix_gives_floats_and_a_stack_gives_arrays():
    rng = np.random.default_rng(30)
    M = crandn(rng, 2, 3, 3)
    for blocks in ([[1, 1], [2, 2]], [[3, 0]], [[-1, 0], [2, 0]]):
        stacked = mussv(M, blocks)
        assert stacked.upper.shape == (2,) and stacked.fallback.shape == (2,)
        assert stacked.blocks == tuple(tuple(b) for b in blocks)
        for k in range(2):
            one = mussv(M[k], blocks)
            assert type(one.upper) is float and type(one.lower) is float
            assert type(one.fallback) is bool and one.fallback is False
            assert one.delta.shape == (3, 3) and one.dl.shape == (3, 3)
            assert one.upper == pytest.approx(stacked.upper[k], rel=1e-3)
            assert_upper_certified(M[k], one)
            assert_delta_certifies(M[k], one, blocks)


# ---------------------------------------------------------------- mussv: closed-form cases


def test_repeated_complex_scalar_spectral_radius_certificate():
    """μ = ρ(M) for δI (N ≥ 2); D = V⁻¹ (eigenvectors) certifies the upper bound."""
    rng = np.random.default_rng(31)
    M = crandn(rng, 4, 4)
    res = mussv(M, [[4, 0]])
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    assert res.method == "spectral_radius" and res.g is None and res.d_blocks is None
    assert res.upper == pytest.approx(rho, rel=1e-9)
    assert res.lower == pytest.approx(rho, rel=1e-12)
    assert np.linalg.norm(res.dl @ M @ np.linalg.inv(res.dr), 2) <= res.upper * (1 + 1e-9)
    assert_delta_certifies(M, res, [[4, 0]])


def test_defective_matrix_repeated_scalar_leaves_the_eigen_path():
    """A Jordan block J (ρ = 1, defective: no eigenvector basis): μ = ρ(J) = 1 all the same.

    inf_D σ̄(D J D⁻¹) = 1 for D = diag(1, t), t → ∞, not attained: the LMI bound is above 1.
    """
    J = np.array([[1.0, 1.0], [0.0, 1.0]], dtype=complex)
    res = mussv(J, [[2, 0]])
    assert res.method == "lmi"
    assert res.lower == pytest.approx(1.0, rel=1e-9)
    assert 1.0 <= res.upper <= 1.01
    assert_upper_certified(J, res)
    assert_delta_certifies(J, res, [[2, 0]])


def test_full_blocks_dscale_certificate_and_d_blocks():
    """F = 3 full blocks: exact bound; d_blocks (last = 1) give σ̄(D M D⁻¹) = upper."""
    rng = np.random.default_rng(32)
    blocks = [[1, 2], [2, 1], [1, 1]]
    structure = parse_blocks(blocks)
    for _ in range(3):
        M = crandn(rng, 4, 4) * np.array([1e3, 1, 1, 1e-2])[:, None]  # badly scaled rows
        res = mussv(M, blocks)
        assert res.method == "dscale" and res.g is None
        assert res.d_blocks.shape == (3,) and res.d_blocks[-1] == 1.0
        d = res.d_blocks
        scaled = d[structure.z_block_index()][:, None] * M / d[structure.w_block_index()]
        assert np.linalg.norm(scaled, 2) == pytest.approx(res.upper, rel=1e-9)
        assert res.lower == pytest.approx(res.upper, rel=1e-3)
        assert_upper_certified(M, res, rtol=1e-10)
        assert_delta_certifies(M, res, blocks)


def test_repeated_scalar_with_full_block_is_exact():
    """S = 1 repeated complex scalar and F = 1 full block (2S + F = 3): the bounds meet."""
    rng = np.random.default_rng(33)
    blocks = [[2, 0], [1, 2]]
    M = crandn(rng, 6, 4, 3)
    res = mussv(M, blocks, tol=1e-5)
    assert res.method == "lmi" and res.g is None and not np.any(res.fallback)
    for k in range(M.shape[0]):
        assert res.lower[k] == pytest.approx(res.upper[k], rel=1e-3)
        assert res.lower[k] <= res.upper[k]
        assert_upper_certified(M[k], _at(res, k))
        assert_delta_certifies(M[k], _at(res, k), blocks)


def test_lmi_method_on_a_repeated_scalar_reaches_the_spectral_radius():
    """method="lmi" with one repeated scalar: inf over full D of σ̄(D M D⁻¹) is ρ(M)."""
    rng = np.random.default_rng(34)
    M = crandn(rng, 3, 3)
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    res = mussv(M, [[3, 0]], method="lmi", tol=1e-6)
    assert res.method == "lmi" and res.d_blocks is None
    assert rho * (1 - 1e-9) <= res.upper <= rho * (1 + 1e-4)
    assert res.lower == pytest.approx(rho, rel=1e-4)
    assert_upper_certified(M, res)
    assert_delta_certifies(M, res, [[3, 0]])


def test_dscale_method_on_repeated_scalars_is_valid_and_more_conservative():
    rng = np.random.default_rng(35)
    blocks = [[2, 0], [1, 1], [1, 1]]
    M = crandn(rng, 4, 4)
    forced = mussv(M, blocks, method="dscale")
    exact = mussv(M, blocks)
    assert forced.method == "dscale" and exact.method == "lmi"
    assert forced.upper >= exact.upper * (1 - 1e-9)
    assert_upper_certified(M, forced)
    assert_delta_certifies(M, forced, blocks)
    assert forced.lower <= exact.upper * (1 + 1e-9)


# ------------------------------------------------------------------- mussv: real blocks


def test_rank_one_real_mu_lmi_and_dscale_lower_bounds():
    """Rank-one M = a bᴴ, real scalars: μ by the formula; both methods' lower bounds reach it."""
    rng = np.random.default_rng(36)
    for n in (3,):
        a, b = crandn(rng, n), crandn(rng, n)
        M = np.outer(a, b.conj())
        blocks = [[-1, 0]] * n
        mu = rank_one_real_mu(b.conj() * a)
        for method in ("auto", "dscale"):
            res = mussv(M, blocks, method=method, tol=1e-6)
            assert res.lower == pytest.approx(mu, rel=1e-6), method
            assert res.upper >= mu * (1 - 1e-9)
            assert_delta_certifies(M, res, blocks)
            assert_upper_certified(M, res)
        assert mussv(M, blocks, tol=1e-6).upper == pytest.approx(mu, rel=1e-3)


@pytest.mark.parametrize("second_real", [True, False])
def test_two_scalars_closed_form(second_real):
    """Δ = diag(δ1 real, δ2 real or complex) on 2×2 M: closed form of test_mussv_properties."""
    rng = np.random.default_rng(37 + second_real)
    blocks = [[-1, 0], [-1, 0] if second_real else [1, 1]]
    # (The D-G upper bound is not exact for real blocks: only its certificate is checked.)
    for _ in range(2):
        M = crandn(rng, 2, 2)
        mu = mu_two_scalars(M, second_real)
        for method in ("auto", "dscale"):
            res = mussv(M, blocks, method=method)
            assert res.lower == pytest.approx(mu, rel=1e-6), method
            assert res.upper >= mu * (1 - 1e-9)
            assert_delta_certifies(M, res, blocks)
            assert_upper_certified(M, res)


def test_real_stack_over_frequency_warm_start():
    """A stack of real-structure problems: every frequency certified, each lower bound as good
    as the one-matrix run's (the warm start from the previous frequency only adds starts)."""
    rng = np.random.default_rng(39)
    blocks = [[-1, 0], [-1, 0], [1, 1]]
    M = crandn(rng, 3, 3, 3)
    for method in ("auto", "dscale"):
        res = mussv(M, blocks, method=method)
        for k in range(3):
            one = _at(res, k)
            assert_upper_certified(M[k], one)
            assert_delta_certifies(M[k], one, blocks)
            assert one.lower <= one.upper * (1 + 1e-12)
            assert one.lower > 0


def test_dscale_mixed_with_a_rectangular_full_block():
    """Real scalar with a 2×1 full block, method="dscale": the random real starts touch only
    the real block; bounds certified, and no larger than the complex bound."""
    rng = np.random.default_rng(54)
    blocks = [[-1, 0], [2, 1]]
    M = crandn(rng, 2, 3)
    res = mussv(M, blocks, method="dscale")
    assert_delta_certifies(M, res, blocks)
    assert_upper_certified(M, res)
    assert res.lower <= mussv(M, [[1, 1], [2, 1]]).upper * (1 + 1e-9)


def test_real_matrix_with_repeated_real_scalar():
    """δ I_2 real with a full block: a real M has the real destabilizing directions."""
    M = np.array([[2.0, 1.0, 0.5], [0.0, -3.0, 1.0], [0.5, 0.2, 1.0]], dtype=complex)
    blocks = [[-2, 0], [1, 1]]
    res = mussv(M, blocks)
    # Δ = diag(δ I_2, δ) with δ = 1/λ real is in the structure: μ ≥ the largest real |λ|.
    lam = np.linalg.eigvals(M)
    real_rho = np.max(np.abs(lam[np.abs(lam.imag) < 1e-12].real))
    assert res.lower >= real_rho * (1 - 1e-9)
    assert_delta_certifies(M, res, blocks)
    assert_upper_certified(M, res)
    assert res.g is not None and res.g.shape == (3, 3)


def test_slicot_ab13md_example_quick():
    """SLICOT AB13MD example: D-G bound 0.4174753408D+02 (AB13MD.res, 10 digits)."""
    M = slicot_ab13md_example()
    blocks = [[-1, 0], [-1, 0], [2, 2], [1, 1], [1, 1]]
    res = mussv(M, blocks, tol=1e-7)
    assert res.upper == pytest.approx(41.74753408, rel=1e-8)
    assert_upper_certified(M, res)
    assert_delta_certifies(M, res, blocks)
    assert res.lower >= 0.9 * res.upper


def test_complex_matrix_one_real_scalar_has_mu_zero():
    """det(1 − m δ) ≠ 0 for real δ when Im m ≠ 0: μ = 0, for both methods."""
    for method in ("auto", "dscale"):
        res = mussv(np.array([[1.0 + 2.0j]]), [[-1, 0]], method=method)
        assert res.lower == 0.0 and np.all(res.delta == 0)
        assert 0.0 <= res.upper <= 1e-6 * (1 if method == "auto" else 1e6 * np.sqrt(5))


# ------------------------------------------------------------------------- mu_upper parts


def test_top_singular_triplet_matches_lapack():
    rng = np.random.default_rng(40)
    cases = [
        crandn(rng, 4, 5, 3),
        crandn(rng, 2, 3, 1),  # one column
        np.stack([np.diag([2.0, 2.0, 1.0]), np.diag([1.0, 3.0, 3.0])]).astype(complex),  # σ̄ twice
        np.stack([np.outer([1, 2j, 0], [1, 1, 1j])]).astype(complex),  # rank one
        np.zeros((1, 3, 3), dtype=complex),
    ]
    for A in cases:
        V = np.ones((A.shape[0], A.shape[2], 2), dtype=complex)
        V[:, :, 1] = np.exp(1j * np.arange(A.shape[2]))
        sigma, u, v, _ = mu_upper.top_singular_triplet(A, V, 200)
        exact = np.linalg.norm(A, 2, axis=(1, 2))
        np.testing.assert_allclose(sigma, exact, rtol=1e-10, atol=1e-300)
        for k in range(A.shape[0]):
            if exact[k] > 0:
                np.testing.assert_allclose(np.linalg.norm(v[k]), 1.0, rtol=1e-12)
                np.testing.assert_allclose(A[k] @ v[k], sigma[k] * u[k], atol=1e-8 * exact[k])
        np.testing.assert_allclose(mu_upper.sigma_max(A), exact, rtol=1e-12)
        wide = A.transpose(0, 2, 1)
        np.testing.assert_allclose(mu_upper.sigma_max(wide), exact, rtol=1e-12)


def test_orthonormalize2_gives_orthonormal_pairs():
    rng = np.random.default_rng(41)
    n = 4
    V = crandn(rng, 3, n, 2)
    V[1, :, 0] = 0.0  # first direction annihilated
    V[2, :, 1] = 2.0 * V[2, :, 0]  # second parallel to the first
    W = mu_upper._orthonormalize2(V.copy())
    for k in range(3):
        np.testing.assert_allclose(W[k].conj().T @ W[k], np.eye(2), atol=1e-12)
    # The first direction is kept where it was non-zero.
    for k in (0, 2):
        v0 = V[k, :, 0] / np.linalg.norm(V[k, :, 0])
        assert abs(np.vdot(v0, W[k, :, 0])) == pytest.approx(1.0, rel=1e-12)


def test_scaled_sigma_gradient_matches_finite_differences():
    rng = np.random.default_rng(42)
    blocks = [[1, 1], [2, 1], [1, 2]]
    structure = parse_blocks(blocks)
    n_z, n_w = dims(blocks)
    M = crandn(rng, 2, n_z, n_w)
    fun = mu_upper.ScaledSigma(M, structure)
    x = rng.uniform(-0.5, 0.5, (2, 3))
    V = np.ones((2, n_w, 2), dtype=complex)
    V[:, :, 1] = np.exp(1j * np.arange(n_w))
    sigma, grad, _ = fun(x, np.arange(2), V, 300)
    np.testing.assert_allclose(sigma, mu_upper.sigma_max(fun.scaled(x, np.arange(2))), rtol=1e-10)
    h = 1e-6
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        plus = mu_upper.sigma_max(fun.scaled(x + e, np.arange(2)))
        minus = mu_upper.sigma_max(fun.scaled(x - e, np.arange(2)))
        np.testing.assert_allclose(grad[:, i], (plus - minus) / (2 * h), rtol=1e-5, atol=1e-8)


def test_osborne_start_balances_block_norms():
    """Stationarity of ‖D M D⁻¹‖_F² in log d: each block's off-diagonal row and column
    Frobenius norms are equal at the balanced scaling; the last block's log d is 0."""
    rng = np.random.default_rng(43)
    blocks = [[1, 1], [2, 2], [1, 2]]
    structure = parse_blocks(blocks)
    n_z, n_w = dims(blocks)
    M = crandn(rng, 2, n_z, n_w) * 10.0 ** rng.uniform(-3, 3, (2, n_z, 1))
    x = mu_upper.osborne_start(M, structure, sweeps=500, tol=1e-13)
    assert np.all(x[:, -1] == 0.0)
    zi, wi = structure.z_block_index(), structure.w_block_index()
    for k in range(2):
        B = np.exp(x[k, zi])[:, None] * M[k] / np.exp(x[k, wi])[None, :]
        for i in range(3):
            off = zi[:, None] != wi[None, :]
            row = np.sum(np.abs(B[(zi == i)[:, None] & off]) ** 2)
            col = np.sum(np.abs(B[off & (wi == i)[None, :]]) ** 2)
            assert row == pytest.approx(col, rel=1e-6)


def test_triangular_matrix_diagonal_structure():
    """Triangular M: inf over D of σ̄(D M D⁻¹) is not attained; the bounds still meet."""
    M = np.array([[1.0, 1.0], [0.0, 1.0]], dtype=complex)
    res = mussv(M, [[1, 1], [1, 1]])
    # μ(triangular, diagonal Δ) = max |m_ii| = 1: det(I − M Δ) = Π (1 − m_ii δ_i).
    assert res.lower == pytest.approx(1.0, rel=1e-9)
    assert res.upper == pytest.approx(1.0, rel=1e-6)


def test_bfgs_reaches_the_certified_lower_bound():
    """F = 3 (exact structure): min over D of σ̄(D M D⁻¹) = μ ≥ the certified lower bound."""
    rng = np.random.default_rng(44)
    blocks = [[1, 1], [1, 1], [1, 1]]
    structure = parse_blocks(blocks)
    M = crandn(rng, 4, 3, 3) * 10.0 ** rng.uniform(-1, 1, (4, 3, 1))
    fun = mu_upper.ScaledSigma(M, structure)
    x, f = mu_upper.bfgs_log_d(fun, np.zeros((4, 3)), maxit=200, rtol=1e-10)
    np.testing.assert_allclose(f, mu_upper.sigma_max(fun.scaled(x, np.arange(4))), rtol=1e-8)
    lower = mussv(M, blocks, tol=1e-6).lower
    assert np.all(f >= lower * (1 - 1e-9))
    np.testing.assert_allclose(f, lower, rtol=1e-4)
    assert np.all(x[:, -1] == 0.0)


def test_scalar_dscale_upper_certifies_and_warm_starts():
    rng = np.random.default_rng(45)
    blocks = [[1, 1], [2, 2]]
    structure = parse_blocks(blocks)
    M = crandn(rng, 3, 3, 3)
    res = scalar_dscale_upper(M, blocks)
    lower = mussv(M, blocks).lower
    d = res.d_blocks
    scaled = d[:, structure.z_block_index(), None] * M / d[:, None, structure.w_block_index()]
    np.testing.assert_allclose(np.linalg.norm(scaled, 2, axis=(1, 2)), res.upper, rtol=1e-10)
    np.testing.assert_allclose(res.upper, lower, rtol=1e-3)  # F = 2: exact
    assert np.all(res.lower <= res.upper * (1 + 1e-12)) and np.all(res.lower > 0)
    # A warm start at the optimum, given unnormalized, gives the optimum again.
    warm = scalar_dscale_upper(M, blocks, d0=7.0 * d)
    np.testing.assert_allclose(warm.upper, res.upper, rtol=1e-3)
    np.testing.assert_allclose(warm.d_blocks[:, -1], 1.0)
    one = scalar_dscale_upper(M[0], blocks, d0=[2.0, 1.0])
    assert one.upper.shape == (1,) and one.upper[0] == pytest.approx(res.upper[0], rel=1e-3)


def test_power_bounds_scaling_is_the_optimal_d():
    """At the power iteration's fixed point, d_i² = ‖w_i‖/‖a_i‖ makes σ̄(D M D⁻¹) = μ."""
    rng = np.random.default_rng(46)
    blocks = [[1, 1], [1, 1], [1, 1]]
    structure = parse_blocks(blocks)
    M = crandn(rng, 3, 3, 3)
    starts = [crandn(rng, 3, 3) for _ in range(4)]
    lower, delta, x = mu_upper.power_bounds(M, structure, starts, 300)
    fun = mu_upper.ScaledSigma(M, structure)
    upper = mu_upper.sigma_max(fun.scaled(x, np.arange(3)))
    exact = mussv(M, blocks, tol=1e-6)
    assert np.all(x[:, -1] == 0.0)
    np.testing.assert_allclose(lower, exact.upper, rtol=1e-3)
    np.testing.assert_allclose(upper, exact.upper, rtol=1e-3)
    for k in range(3):
        assert np.linalg.norm(delta[k], 2) * lower[k] == pytest.approx(1.0, rel=1e-9)


# ------------------------------------------------------------------------- mu_lower parts


def test_certify_delta_real_only_takes_the_largest_real_eigenvalue():
    """M with eigenvalues 3i, −3i (complex) and 2 (real), Δ = I."""
    M = np.array([[[0.0, -3.0, 0.0], [3.0, 0.0, 0.0], [0.0, 0.0, 2.0]]], dtype=complex)
    eye = np.eye(3, dtype=complex)[None]
    lower, delta = mu_lower.certify_delta(M, eye)
    assert lower[0] == pytest.approx(3.0, rel=1e-12)
    lower, delta = mu_lower.certify_delta(M, eye, real_only=True)
    assert lower[0] == pytest.approx(2.0, rel=1e-12)
    np.testing.assert_allclose(delta[0], eye[0] / 2.0, rtol=1e-12)
    lower, delta = mu_lower.certify_delta(np.zeros((1, 2, 2), dtype=complex), np.eye(2)[None])
    assert lower[0] == 0.0 and np.all(delta == 0)


def test_power_iteration_on_one_full_block_gives_sigma_max():
    rng = np.random.default_rng(47)
    structure = parse_blocks([[3, 2]])
    M = crandn(rng, 2, 2, 3)
    a, w = mu_lower.complex_power_iteration(M, structure, crandn(rng, 2, 3), 100)
    delta = mu_lower.delta_from_vectors(structure, a, w)
    for k in range(2):
        assert np.linalg.norm(delta[k], 2) == pytest.approx(1.0, rel=1e-12)
    lower, _ = mu_lower.certify_delta(M, delta)
    np.testing.assert_allclose(lower, np.linalg.norm(M, 2, axis=(1, 2)), rtol=1e-10)


def test_delta_from_vectors_structure_and_degenerate_vectors():
    structure = parse_blocks([[2, 1], [-2, 0], [2, 0]])
    n_z, n_w = structure.n_z, structure.n_w
    a = np.array([[1.0, 2.0j, -1.0, 1j, 1.0], [0.0, 1.0, 1.0, 0.0, 0.0]], dtype=complex)
    w = np.array([[1j, 1.0, -2.0, 1.0, 3.0, 0.5], [1.0, 0.0, 0.0, 1.0, 0.0, 0.0]], dtype=complex)
    assert a.shape[1] == n_z and w.shape[1] == n_w
    delta = mu_lower.delta_from_vectors(structure, a, w)
    # Full block: w aᴴ / (‖w‖‖a‖) (norm 1); with a zero a-part, the unit entry.
    full = np.outer(w[0, :2], a[0, :1].conj()) / (np.linalg.norm(w[0, :2]) * abs(a[0, 0]))
    np.testing.assert_allclose(delta[0, :2, :1], full, rtol=1e-12)
    np.testing.assert_allclose(delta[1, :2, :1], [[1.0], [0.0]])
    # Real scalar: the sign of Re(aᴴ w); a repeated complex scalar: the phase of aᴴ w.
    s_real = np.vdot(a[0, 1:3], w[0, 2:4])
    np.testing.assert_allclose(delta[0, 2:4, 1:3], np.sign(s_real.real) * np.eye(2))
    s_cplx = np.vdot(a[0, 3:5], w[0, 4:6])
    np.testing.assert_allclose(delta[0, 4:6, 3:5], s_cplx / abs(s_cplx) * np.eye(2))
    np.testing.assert_allclose(delta[1, 4:6, 3:5], np.eye(2))  # aᴴ w = 0: phase 1
    for k in range(2):
        assert np.linalg.norm(delta[k], 2) == pytest.approx(1.0, rel=1e-12)


def test_screened_starts_have_eigenvalue_near_one():
    rng = np.random.default_rng(48)
    structure = parse_blocks([[-1, 0], [-1, 0], [1, 1]])
    M = crandn(rng, 3, 3)
    delta_unit = np.eye(3, dtype=complex)
    starts = mu_lower.screened_starts(M, structure, delta_unit, rng, samples=64, keep=3)
    assert 1 <= len(starts) <= 3
    for d in starts:
        assert np.allclose(d, np.diag(np.diag(d)))
        assert abs(d[0, 0].imag) < 1e-15 and abs(d[1, 1].imag) < 1e-15
        lam = np.linalg.eigvals(M @ d)
        near = lam[np.argmin(np.abs(lam - 1.0))]
        assert near.real == pytest.approx(1.0, rel=1e-12)
        assert abs(near.imag) <= 0.051
    none = mu_lower.screened_starts(M, structure, delta_unit, rng, floor=1e12, samples=64)
    assert none == []


def test_mixed_local_search_finds_the_rank_one_real_mu():
    rng = np.random.default_rng(49)
    a, b = crandn(rng, 3), crandn(rng, 3)
    M = np.outer(a, b.conj())
    blocks = [[-1, 0]] * 3
    structure = parse_blocks(blocks)
    mu = rank_one_real_mu(b.conj() * a)
    start = mu_lower.screened_starts(M, structure, np.eye(3, dtype=complex), rng)
    lower, delta = mu_lower.mixed_local_search(M, structure, start, max_starts=len(start))
    assert lower == pytest.approx(mu, rel=1e-6)
    assert np.linalg.norm(delta, 2) * lower == pytest.approx(1.0, rel=1e-9)
    assert abs(np.linalg.det(np.eye(3) - M @ delta)) < 1e-9
    assert np.allclose(delta.imag, 0.0) and np.allclose(delta, np.diag(np.diag(delta)))
    assert mu_lower.mixed_local_search(M, structure, [])[0] == 0.0


def test_mixed_local_search_with_a_full_block():
    """Real scalar + full 2×2 block: certified Δ in the structure."""
    rng = np.random.default_rng(50)
    blocks = [[-1, 0], [2, 2]]
    structure = parse_blocks(blocks)
    M = crandn(rng, 3, 3)
    res = mussv(M, blocks)
    lower, delta = mu_lower.mixed_local_search(M, structure, [res.delta * res.lower])
    assert 0 < lower <= res.upper * (1 + 1e-9)
    fake = type("R", (), dict(lower=lower, delta=delta))
    assert_delta_certifies(M, fake, blocks)


# --------------------------------------------------------------------------- mu_lmi parts


def test_certified_beta_identity_scalings_is_sigma_max():
    rng = np.random.default_rng(51)
    structure = parse_blocks([[-1, 0], [2, 2]])
    solver = mu_lmi.LmiUpperBound(structure)
    M = crandn(rng, 3, 3)
    eye = np.eye(3, dtype=complex)
    beta = solver.certified_beta(M, eye, eye, np.zeros((3, 3), dtype=complex))
    assert beta == pytest.approx(np.linalg.norm(M, 2), rel=1e-12)
    assert solver.certified_beta(M, eye, np.diag([1.0, 0.0, 1.0]), 0 * eye) == np.inf


def test_certified_beta_one_real_scalar_closed_form():
    """1×1 M = m, real δ, D = 1, G = g: β² = |m|² + 2 g Im m (by hand: j(m̄ g − g m))."""
    structure = parse_blocks([[-1, 0]])
    solver = mu_lmi.LmiUpperBound(structure)
    m = 1.0 + 0.5j
    one = np.ones((1, 1), dtype=complex)
    for g in (0.0, -0.5, -1.0):
        beta = solver.certified_beta(np.array([[m]]), one, one, g * one)
        assert beta == pytest.approx(np.sqrt(abs(m) ** 2 + 2 * g * m.imag), rel=1e-12)


def test_lmi_solve_certificate_and_monotone_descent():
    """solve() from a known upper bound returns a (D, G) certifying a lower β, for M itself."""
    rng = np.random.default_rng(52)
    blocks = [[-1, 0], [2, 0], [1, 1]]
    structure = parse_blocks(blocks)
    solver = mu_lmi.LmiUpperBound(structure)
    M = 50.0 * crandn(rng, 4, 4)
    start = np.linalg.norm(M, 2)
    beta, Dz, Dw, G = solver.solve(M, start, 0.0, 1e-6)
    assert beta < start
    L = M.conj().T @ Dz @ M + 1j * (M.conj().T @ G - G.conj().T @ M)
    X = L - beta**2 * Dw
    assert np.linalg.eigvalsh(0.5 * (X + X.conj().T))[-1] <= 1e-8 * np.linalg.norm(L, 2)
    ref = mussv(M, blocks, tol=1e-6)
    assert beta >= ref.lower * (1 - 1e-9)
    assert beta == pytest.approx(ref.upper, rel=1e-3)
    # Stopping early at a floor just below the start: one step, still certified.
    early, *_ = solver.solve(M, start, beta_floor=start, tol=1e-6)
    assert beta * (1 - 1e-6) <= early < start


def test_lmi_limits_keep_the_sdp_bounded_for_mu_zero():
    """Nilpotent M with two real scalars: μ = 0, the G box keeps the SDP bounded."""
    M = np.array([[0.0, 1.0], [0.0, 0.0]], dtype=complex)
    res = mussv(M, [[-1, 0], [-1, 0]])
    assert res.lower == 0.0 and 0.0 <= res.upper <= 1e-6
    assert_upper_certified(M, res)


@pytest.mark.parametrize("seed", [13, 20])
def test_two_real_scalars_found_only_by_the_screened_starts(seed):
    """Complex 2×2 M, two real scalars: the destabilizing Δ is an isolated point that the
    projected complex Δ does not reach (seeds found so: without the screened starts the lower
    bound is 0); with them both methods reach the closed-form μ."""
    M = crandn(np.random.default_rng(seed), 2, 2)
    blocks = [[-1, 0], [-1, 0]]
    mu = mu_two_scalars(M, True)
    assert mu > 0
    for method in ("auto", "dscale"):
        res = mussv(M, blocks, method=method)
        assert res.lower == pytest.approx(mu, rel=1e-6), method
        assert_delta_certifies(M, res, blocks)
        assert_upper_certified(M, res)


class _FakeSolution:
    def __init__(self, status, x):
        self.status, self.x = status, x


class _FakeClarabel:
    """Clarabel stand-in: returns the given (status, x) in turn and counts the solves."""

    def __init__(self, real, outcomes):
        self._real, self.outcomes, self.calls = real, list(outcomes), 0
        self.PSDTriangleConeT = real.PSDTriangleConeT

    def DefaultSolver(self, *args):
        fake = self

        class _Solver:
            def solve(self):
                fake.calls += 1
                return _FakeSolution(*fake.outcomes.pop(0))

        return _Solver()


def test_solve_sdp_retries_only_when_the_first_settings_fail():
    structure = parse_blocks([[-1, 0], [1, 1]])
    solver = mu_lmi.LmiUpperBound(structure)
    M = crandn(np.random.default_rng(53), 2, 2)
    Mh = M.conj().T
    L = Mh @ solver.dz @ M + 1j * (Mh @ solver.gg - solver.gg.conj().transpose(0, 2, 1) @ M)
    Lm = mu_lmi._svec_embedded(0.5 * (L + L.conj().transpose(0, 2, 1)))
    ref = mu_lmi._svec_embedded(np.eye(2)[None])[0]
    first, second = np.full(solver.n_var, 1.0), np.full(solver.n_var, 2.0)
    real = solver._clarabel
    cases = [
        ([("Solved", first), ("Solved", second)], first, 1),
        ([("AlmostSolved", first), ("Solved", second)], first, 1),
        ([("MaxIterations", first), ("Solved", second)], second, 2),
        ([("MaxIterations", first), ("NumericalError", [np.nan] * solver.n_var)], first, 2),
        ([("NumericalError", [np.nan] * solver.n_var)] * 2, None, 2),
        ([("NumericalError", [1.0])] * 2, None, 2),  # wrong size: no iterate
    ]
    for outcomes, expected, calls in cases:
        solver._clarabel = _FakeClarabel(real, outcomes)
        x = solver._solve_sdp(M, Lm, 1.0, ref)
        assert solver._clarabel.calls == calls
        if expected is None:
            assert x is None
        else:
            np.testing.assert_array_equal(x, expected)
    # With every solve failing, solve() reports no bound (inf) and mussv falls back, flagged.
    solver._clarabel = _FakeClarabel(real, [("NumericalError", [np.nan] * solver.n_var)] * 2)
    assert solver.solve(M, 1.0)[0] == np.inf


def _needs_refinement():
    """A seeded 3×3 draw (the 99th of this generator) whose Osborne and power-iteration
    scalings leave a 2 % gap that only the BFGS refinement closes."""
    rng = np.random.default_rng(11)
    M = crandn(rng, 200, 3, 3)
    M = M * 10.0 ** rng.uniform(-2, 2, (200, 3, 1))
    return M[98]


def test_scalar_dscale_upper_refines_to_the_exact_bound():
    """F = 3 (exact): the default tol 1e-4 drives the upper bound to μ = the lower bound."""
    M = _needs_refinement()
    blocks = [[1, 1], [1, 1], [1, 1]]
    res = scalar_dscale_upper(M, blocks)
    certified = mussv(M, blocks)
    assert_delta_certifies(M, certified, blocks)
    assert res.upper[0] >= certified.lower * (1 - 1e-9)
    assert res.upper[0] <= certified.lower * (1 + 1e-4)
    assert res.lower[0] <= res.upper[0] and res.lower[0] >= res.upper[0] * (1 - 1e-4)
    # BFGS with its default settings from the Osborne start reaches the same bound.
    structure = parse_blocks(blocks)
    fun = mu_upper.ScaledSigma(M[None], structure)
    _, f = mu_upper.bfgs_log_d(fun, mu_upper.osborne_start(M[None], structure))
    assert certified.lower * (1 - 1e-9) <= f[0] <= certified.lower * (1 + 1e-4)
    # Real blocks: no complex lower bound is returned, one nan per frequency.
    real = scalar_dscale_upper(crandn(np.random.default_rng(55), 3, 2, 2), [[-1, 0], [1, 1]])
    assert real.lower.shape == (3,) and np.all(np.isnan(real.lower))
    assert real.upper.shape == (3,) and real.d_blocks.shape == (3, 2)
