"""ncfsyn (Glover–McFarlane H∞ loop shaping): textbook value, independent optima, properties."""

import control as ct
import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from magrobust import InvalidInputError, PlantAssumptionError, hinfnorm, hinfsyn
from magrobust.lti.norms import is_stable
from magrobust.synthesis.loopshaping import ncf_closed_loop, ncf_generalized_plant, ncfsyn

s = ct.tf("s")


@pytest.fixture(scope="module")
def example_9_3():
    G = 200 / (10 * s + 1) / (0.05 * s + 1) ** 2
    return G, ncfsyn(G, (s + 2) / s)


def test_skogestad_example_9_3_gamma_min(example_9_3):
    # Skogestad & Postlethwaite, Multivariable Feedback Control (2nd ed. 2005), Example 9.3:
    # G = 200/((10s+1)(0.05s+1)²), W1 = (s+2)/s gives γ_min = 2.34 (printed to 3 digits;
    # RobustAndOptimalControl.jl's glover_mcfarlane test checks the same with atol 0.005).
    _, result = example_9_3
    assert result.gamma_min == pytest.approx(2.34, abs=5e-3)
    # b_max = 1/γ_min: the printed 2.34 ± 0.005 puts it within [1/2.345, 1/2.335]
    assert 1 / 2.345 <= result.b_max <= 1 / 2.335


def test_example_9_3_optimum_by_hinfsyn(example_9_3):
    # Independent optimum: the four-block problem min ‖[I; K](I − Gs K)⁻¹[I, Gs]‖∞ solved as
    # a general H∞ problem by magrobust.hinfsyn (γ-bisection on SLICOT SB10FD, slycot 0.7.1),
    # which knows nothing of coprime factors or of √(1 + ρ(XZ)).
    _, result = example_9_3
    P = ncf_generalized_plant(result.Gs)
    riccati = hinfsyn(P, 1, 1, backoff=0.0, rel_tol=1e-6)
    assert riccati.gamma_bounds[0] <= result.gamma_min * (1 + 1e-6)
    assert riccati.gamma == pytest.approx(result.gamma_min, rel=1e-5)


def test_example_9_3_controller_is_suboptimal_as_designed(example_9_3):
    G, result = example_9_3
    assert result.gamma_min < result.gamma_synthesis
    assert result.gamma_min <= result.gamma <= result.gamma_synthesis * (1 + 1e-9)
    # the stability margin is 1/‖[I; Ks](I − Gs Ks)⁻¹[I, Gs]‖∞, here from frequency responses
    # on a dense grid (the grid peak is within 1e-4 of the true one at 2000 points/decade)
    grid = np.logspace(-3, 4, 14001)
    peak = np.max(four_block_response(result.Gs, result.Ks, grid))
    assert result.stability_margin == pytest.approx(1 / peak, rel=1e-4)
    assert result.gamma == pytest.approx(peak, rel=1e-4)
    # K = W1 Ks, compared as frequency responses.
    w = np.logspace(-2, 3, 7)
    W1 = (s + 2) / s
    np.testing.assert_allclose(
        result.K(1j * w).ravel(), (W1(1j * w) * result.Ks(1j * w)).ravel(), rtol=1e-9
    )
    # The same plant: G W1 and Gs agree.
    np.testing.assert_allclose(
        result.Gs(1j * w).ravel(), (G(1j * w) * W1(1j * w)).ravel(), rtol=1e-9
    )


def test_integrator_b_max_is_one_over_root_two():
    # Vinnicombe, Uncertainty and Feedback (2001): for P = 1/s the optimal normalized
    # coprime-factor margin is b_opt = 1/√2 (scalar CAREs X = Z = 1, ρ(XZ) = 1).
    result = ncfsyn(ct.tf(1, [1, 0]))
    assert result.b_max == pytest.approx(1 / np.sqrt(2), rel=1e-12)


def four_block_response(G, K, w: np.ndarray) -> np.ndarray:
    """σ̄ of [I; K](I − GK)⁻¹[I, G] at s = jω, from the frequency responses of G and K."""
    g = np.moveaxis(np.atleast_3d(G(1j * w)), -1, 0).reshape(len(w), G.noutputs, G.ninputs)
    k = np.moveaxis(np.atleast_3d(K(1j * w)), -1, 0).reshape(len(w), K.noutputs, K.ninputs)
    ny = G.noutputs
    So = np.linalg.inv(np.eye(ny) - g @ k)
    left = np.concatenate([np.broadcast_to(np.eye(ny), So.shape), k], axis=1)
    right = np.concatenate([np.broadcast_to(np.eye(ny), So.shape), g], axis=2)
    return np.linalg.svd(left @ So @ right, compute_uv=False)[:, 0]


def random_plant(seed: int, n: int, unstable: bool) -> ct.StateSpace:
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    shift = 0.5 if unstable else -0.5
    A = A - (np.max(np.linalg.eigvals(A).real) - shift) * np.eye(n)
    B, C = rng.standard_normal((n, 1)), rng.standard_normal((1, n))
    D = rng.standard_normal((1, 1)) * rng.integers(0, 2)
    return ct.ss(A, B, C, D)


def hankel_gamma_min(G: ct.StateSpace) -> float:
    """(1 − ‖[N M]‖_H²)^(-1/2) from the normalized left coprime factors (S&P eq. 9.64).

    A different route from √(1 + ρ(XZ)): the Hankel singular value of the stable factors,
    from their controllability and observability Gramians (Lyapunov equations only).
    """
    A, B, C, D = (np.asarray(M, float) for M in (G.A, G.B, G.C, G.D))
    R = np.eye(C.shape[0]) + D @ D.T
    S = np.eye(B.shape[1]) + D.T @ D
    A_bar = A - B @ np.linalg.solve(S, D.T @ C)
    Z = scipy.linalg.solve_continuous_are(A_bar.T, C.T, B @ np.linalg.solve(S, B.T), R)
    H = -(B @ D.T + Z @ C.T) @ np.linalg.inv(R)
    R_half = np.linalg.inv(scipy.linalg.sqrtm(R)).real
    A_f = A + H @ C
    B_f = np.hstack([B + H @ D, H])
    C_f = R_half @ C
    P = scipy.linalg.solve_continuous_lyapunov(A_f, -B_f @ B_f.T)
    Q = scipy.linalg.solve_continuous_lyapunov(A_f.T, -C_f.T @ C_f)
    hankel_sq = float(np.max(np.linalg.eigvals(P @ Q).real))
    return 1.0 / np.sqrt(1.0 - hankel_sq)


@settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(1, 4),
    unstable=st.booleans(),
    factor=st.floats(1.05, 2.0),
)
def test_gamma_is_the_four_block_norm_and_matches_the_hankel_route(seed, n, unstable, factor):
    G = random_plant(seed, n, unstable)
    result = ncfsyn(G, gamma_factor=factor)
    # γ is the four-block norm: reached at the reported peak, not exceeded on a grid
    # (pointwise frequency responses, not the lft that produced it).
    if np.isfinite(result.peak_frequency_rad_s):
        w_peak = np.array([result.peak_frequency_rad_s])
        peak = four_block_response(result.Gs, result.Ks, w_peak)[0]
        assert peak == pytest.approx(result.gamma, rel=1e-6)
    grid = four_block_response(result.Gs, result.Ks, np.logspace(-3, 3, 600))
    assert np.max(grid) <= result.gamma * (1 + 1e-9)
    assert result.gamma_min * (1 - 1e-8) <= result.gamma <= factor * result.gamma_min * (1 + 1e-6)
    # The Hankel route loses digits as 1 − ‖[N M]‖_H² → 0 (relative error ~ ε γ²).
    if result.gamma_min < 30:
        assert result.gamma_min == pytest.approx(hankel_gamma_min(G), rel=1e-6)
    assert is_stable(result.closed_loop)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(a=st.floats(-5, 5), b=st.floats(0.1, 10))
def test_first_order_plant_closed_form(a, b):
    # G = b/(s − a): the scalar CAREs give X = (a + √(a² + b²))/b², Z = a + √(a² + b²),
    # so γ_min = √(1 + (a + √(a² + b²))²/b²) (worked by hand from S&P eqs. 9.66-9.67).
    r = a + np.hypot(a, b)
    result = ncfsyn(ct.tf([b], [1, -a]))
    assert result.gamma_min == pytest.approx(np.sqrt(1 + r**2 / b**2), rel=1e-9)


def test_sign_of_the_plant_flips_the_controller(example_9_3):
    G, result = example_9_3
    flipped = ncfsyn(-G, (s + 2) / s)
    assert flipped.gamma_min == pytest.approx(result.gamma_min, rel=1e-9)
    w = np.array([0.1, 3.0, 40.0])
    np.testing.assert_allclose(flipped.K(1j * w).ravel(), -result.K(1j * w).ravel(), rtol=1e-7)


def test_mimo_plant_with_output_weight():
    # A 2×2 stable plant with W2 ≠ I: the result is still the four-block optimum (hinfsyn).
    G = ct.ss([[-1, 0.5], [0, -2]], np.eye(2), [[1, 0], [1, 1]], np.zeros((2, 2)))
    W2 = ct.ss([], [], [], np.diag([2.0, 0.5]))
    result = ncfsyn(G, W1=(s + 1) / s * ct.ss([], [], [], np.eye(2)), W2=W2)
    optimum = hinfsyn(ncf_generalized_plant(result.Gs), 2, 2, backoff=0.0, rel_tol=1e-6)
    assert optimum.gamma == pytest.approx(result.gamma_min, rel=1e-5)
    assert result.K.ninputs == 2 and result.K.noutputs == 2
    closure = hinfnorm(ncf_closed_loop(result.Gs, result.Ks)).value
    assert closure == pytest.approx(result.gamma, rel=1e-9)


def test_bad_input():
    G = ct.tf(1, [1, 1])
    with pytest.raises(InvalidInputError, match="gamma_factor"):
        ncfsyn(G, gamma_factor=1.0)
    with pytest.raises(InvalidInputError, match="discrete"):
        ncfsyn(ct.tf(1, [1, -0.5], 0.1))
    with pytest.raises(InvalidInputError, match="W1 must be 1×1"):
        ncfsyn(G, W1=ct.ss([], [], [], np.eye(2)))
    uncontrollable_integrator = ct.ss([[0, 0], [0, -1]], [[0], [1]], [[1, 1]], [[0]])
    with pytest.raises(PlantAssumptionError, match="stabilizable"):
        ncfsyn(uncontrollable_integrator)
    with pytest.raises(InvalidInputError, match="K must be"):
        ncf_closed_loop(G, ct.ss([], [], [], np.eye(2)))
