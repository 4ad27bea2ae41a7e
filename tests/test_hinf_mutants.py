"""Fast tests of hinfsyn's parts (the mutation runs of synthesis/hinf*.py use them).

Truth values: a feasibility oracle with a known optimal level γ* for the bisection (the
bracket must contain γ*), the definitions in the docstrings for the conditioning test and the
structurally zero Riccati solutions (closed-form scalar plants), a dense frequency sweep of
σ̄(G(jω)) for the verified closed-loop norm, and python-control's robust_test.py case
(optimal controller K = ss(-3, 1, -1, 0), from Octave's SB10AD).
"""

from __future__ import annotations

import warnings

import control as ct
import numpy as np
import pytest
from test_hinf import skogestad_example_2_11_plant

from magrobust import InfeasibleError, InvalidInputError
from magrobust.lti.norms import hinfnorm
from magrobust.synthesis import hinf, hinf_result, hinf_riccati


class _Level:
    """What a bisection test returns: a controller achieving ``gamma``."""

    def __init__(self, gamma):
        self.gamma = gamma


def _oracle(optimum):
    """Levels γ ≥ γ* are achieved, by a controller whose norm lies halfway between."""
    calls = []

    def test(gamma):
        calls.append(gamma)
        if gamma < optimum:
            return None
        return _Level(optimum + 0.5 * (gamma - optimum))

    return test, calls


@pytest.mark.parametrize("optimum", [1.37, 0.02, 3.0e4, 1.0, 10.0, 7.0e-11])
@pytest.mark.parametrize("rel_tol", [1e-3, 0.1])
def test_bisection_brackets_the_optimal_level(optimum, rel_tol):
    test, calls = _oracle(optimum)
    lower, upper, best, count = hinf_riccati.bisect(test, None, rel_tol)
    assert count == len(calls)
    assert lower < optimum <= upper
    assert upper <= lower * (1 + rel_tol)
    assert best.gamma <= upper and best.gamma >= optimum
    assert best.gamma == min(c for c in calls if c >= optimum) * 0.5 + 0.5 * optimum


def test_bisection_of_a_level_below_the_floor_reports_zero():
    test, calls = _oracle(1e-14)
    lower, upper, best, count = hinf_riccati.bisect(test, None, 1e-3)
    assert lower == 0.0 and count == len(calls)
    assert 1e-14 <= best.gamma <= upper <= 1e-12 * (1 + 1e-9)
    assert min(calls) == pytest.approx(1e-12, rel=1e-9)


def test_bisection_gives_up_above_1e12():
    test, calls = _oracle(2e12)
    with pytest.raises(InfeasibleError) as err:
        hinf_riccati.bisect(test, None, 1e-3)
    assert str(err.value) == (
        "no controller achieves γ ≤ 1e+12: the problem is practically infeasible (check the "
        "weights and the plant's scaling)"
    )
    assert calls == [10.0**k for k in range(13)]


def test_bisection_inside_a_given_bracket():
    test, calls = _oracle(2.5)
    lower, upper, best, count = hinf_riccati.bisect(test, (2.0, 4.0), 1e-3)
    assert calls[0] == 4.0 and count == len(calls)
    assert 2.0 <= lower < 2.5 <= upper <= lower * (1 + 1e-3)
    # A bracket whose lower end is 0 is searched downwards by decades first.
    test, calls = _oracle(0.05)
    lower, upper, _, _ = hinf_riccati.bisect(test, (0.0, 4.0), 1e-2)
    assert lower < 0.05 <= upper <= lower * (1 + 1e-2)
    # 4 gives a controller of norm 2.025 (halfway): the decades go down from there.
    assert calls[:3] == [4.0, pytest.approx(0.2025), pytest.approx(0.02025)]
    # A bracket that already meets the tolerance: just the upper end.
    test, calls = _oracle(1.0)
    lower, upper, best, count = hinf_riccati.bisect(test, (1.0, 1.0005), 1e-3)
    assert (lower, count) == (1.0, 1) and upper == best.gamma == pytest.approx(1.00025)


def test_bisection_bracket_errors():
    test, _ = _oracle(5.0)
    with pytest.raises(InfeasibleError) as err:
        hinf_riccati.bisect(test, (0.5, 1.0), 1e-3)
    assert str(err.value) == (
        "the γ bracket [0.5, 1] is infeasible: SB10FD gave no stabilizing controller within "
        "γ = 1; raise the upper end of gamma_range"
    )
    for bad in [(1.0, 1.0), (2.0, 1.0), (-1.0, 1.0), (0.0, float("inf"))]:
        with pytest.raises(InvalidInputError) as err:
            hinf_riccati.bisect(test, bad, 1e-3)
        assert str(err.value) == (f"gamma_range must satisfy 0 <= lower < upper < inf, got {bad!r}")
    lower, upper, _, _ = hinf_riccati.bisect(test, (0.0, 8.0), 1e-3)
    assert lower < 5.0 <= upper


def _candidate(rcond, k_poles):
    K = ct.ss(np.diag(k_poles), np.ones((len(k_poles), 1)), np.ones((1, len(k_poles))), 0.0)
    if not k_poles:
        K = ct.ss([], [], [], [[1.0]])
    return hinf_riccati.Candidate(K, None, 1.0, 0.0, np.asarray(rcond), 1.0)


def test_well_conditioned_means_riccati_rcond_and_speed():
    """Docstring: Riccati condition estimates (rcond[2:]) ≥ 1e-12 (an exact 0 counts only
    where the solution is zero by structure) and K no faster than 1e4 × max(plant, 1)."""
    plant = ct.ss(np.diag([-2.0, -50.0]), np.eye(2), np.eye(2), 0.0)  # speed 50
    free = np.array([False, False])
    ok = _candidate([0.0, 0.0, 1e-3, 1e-3], [-1e5])
    assert hinf_riccati.is_well_conditioned(ok, plant, free)
    assert hinf_riccati.is_well_conditioned(_candidate([1, 1, 1e-12, 1], [-1e5]), plant, free)
    assert not hinf_riccati.is_well_conditioned(_candidate([1, 1, 9e-13, 1], [-1]), plant, free)
    assert not hinf_riccati.is_well_conditioned(_candidate([1, 1, 1, 9e-13], [-1]), plant, free)
    # rcond[0:2] are not Riccati estimates.
    assert hinf_riccati.is_well_conditioned(_candidate([0, 0, 1, 1], [-1]), plant, free)
    # An exact zero is no estimate where the solution is zero by structure, else it fails.
    zero_y = _candidate([1, 1, 1, 0.0], [-1])
    assert not hinf_riccati.is_well_conditioned(zero_y, plant, free)
    assert hinf_riccati.is_well_conditioned(zero_y, plant, np.array([False, True]))
    assert not hinf_riccati.is_well_conditioned(zero_y, plant, np.array([True, False]))
    tiny_y = _candidate([1, 1, 1, 1e-14], [-1])
    assert not hinf_riccati.is_well_conditioned(tiny_y, plant, np.array([False, True]))
    # Speed: 1e4 × 50 is the limit; a slow plant counts as speed 1.
    assert hinf_riccati.is_well_conditioned(_candidate([1] * 4, [-5e5]), plant, free)
    assert not hinf_riccati.is_well_conditioned(_candidate([1] * 4, [-5.1e5]), plant, free)
    slow = ct.ss([[-1e-3]], [[1.0]], [[1.0]], 0.0)
    assert hinf_riccati.is_well_conditioned(_candidate([1] * 4, [-1e4]), slow, free)
    assert not hinf_riccati.is_well_conditioned(_candidate([1] * 4, [-1.1e4]), slow, free)
    static = ct.ss([], [], [], np.eye(2))
    assert hinf_riccati.is_well_conditioned(_candidate([1] * 4, [-1e4]), static, free)
    assert hinf_riccati.is_well_conditioned(_candidate([1] * 4, []), plant, free)


def _scalar_plant(a, b1, b2, c1, c2, d12, d21):
    """x' = a x + b1 w + b2 u, z = c1 x + d12 u, y = c2 x + d21 w."""
    return ct.ss([[a]], [[b1, b2]], [[c1], [c2]], [[0.0, d12], [d21, 0.0]])


def test_zero_riccati_solutions_closed_form():
    """Y = 0 when D21 is square, invertible and a − b1 c2 / d21 < 0; X = 0 dually."""
    zero = hinf_riccati.zero_riccati_solutions
    assert list(zero(_scalar_plant(1.0, 1.0, 1.0, 1.0, 3.0, 1.0, 1.0), 1, 1)) == [False, True]
    assert list(zero(_scalar_plant(1.0, 1.0, 3.0, 1.0, 0.5, 1.0, 1.0), 1, 1)) == [True, False]
    assert list(zero(_scalar_plant(-1.0, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0), 1, 1)) == [True, True]
    assert list(zero(_scalar_plant(1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0), 1, 1)) == [False, False]
    assert list(zero(_scalar_plant(-1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0), 1, 1)) == [False, False]
    # Non-square D12 (two performance outputs, one control): X is not zero by structure.
    P = ct.ss([[-1.0]], [[1.0, 1.0]], [[0.0], [0.0], [1.0]], [[0, 1.0], [0, 1.0], [1.0, 0]])
    assert list(zero(P, 1, 1)) == [False, True]


def test_balanced_is_a_state_similarity_that_balances():
    A = np.array([[-1.0, 1e4], [1e-4, -2.0]])
    P = ct.ss(A, [[1e3], [1e-3]], [[1e-3, 1e3]], [[0.5]])
    Pb = hinf_riccati.balanced(P)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(Pb.A)), np.sort(np.linalg.eigvals(A)))
    np.testing.assert_array_equal(Pb.D, P.D)
    for w in (0.1, 1.0, 10.0):
        np.testing.assert_allclose(Pb(1j * w), P(1j * w), rtol=1e-10)
    # [A B; C 0] balanced: entries within a few orders of magnitude instead of 1e7.
    system = np.block([[Pb.A, Pb.B], [Pb.C, np.zeros((1, 1))]])
    nonzero = np.abs(system[system != 0])
    assert nonzero.max() / nonzero.min() < 1e4
    static = ct.ss([], [], [], [[2.0]])
    assert hinf_riccati.balanced(static) is static


def _pc_plant():
    return ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 0]])


@pytest.fixture(scope="module")
def example_2_11():
    with warnings.catch_warnings():  # python-control's augw uses its deprecated connect
        warnings.simplefilter("ignore", FutureWarning)
        return ct.ss(skogestad_example_2_11_plant())


def test_riccati_controller_accepts_only_verified_levels(example_2_11):
    """S&P Example 2.11 (γ_opt = 1.37, 3 digits): γ = 2 is achieved, 1.3 is not."""
    P = example_2_11
    candidate = hinf_riccati.riccati_controller(P, 1, 1, 2.0)
    assert candidate is not None and candidate.gamma_synthesis == 2.0
    loop = P.lft(candidate.K, nu=1, ny=1)
    assert np.all(np.linalg.eigvals(loop.A).real < 0)
    assert candidate.gamma == pytest.approx(_sweep_norm(loop), rel=1e-3)
    assert 1.365 <= candidate.gamma <= 2.0
    assert candidate.rcond.shape == (4,)
    assert hinf_riccati.riccati_controller(P, 1, 1, 1.3) is None
    # The loop is closed with the true plant when one is given.
    balanced = hinf_riccati.balanced(P)
    again = hinf_riccati.riccati_controller(balanced, 1, 1, 2.0, true_plant=P)
    assert again.gamma == pytest.approx(hinfnorm(P.lft(again.K, nu=1, ny=1)).value, rel=1e-9)


def test_riccati_synthesis_brackets_the_published_optimum_and_backs_off(example_2_11):
    P = example_2_11
    exact = hinf_riccati.riccati_synthesis(P, 1, 1, None, 1e-3, 0.0)
    lower, upper = exact.bracket
    assert lower <= 1.375 and upper >= 1.365  # S&P: 1.37
    assert upper <= lower * (1 + 1e-3)
    assert exact.best.gamma <= upper and exact.best.gamma_synthesis <= upper * (1 + 1e-3)
    backed = hinf_riccati.riccati_synthesis(P, 1, 1, None, 1e-3, 0.01)
    factor = backed.best.gamma_synthesis / backed.bracket[1] - 1
    assert any(factor == pytest.approx(0.01 * 2**k, rel=1e-9) for k in range(5))
    steps = round(np.log2(factor / 0.01)) + 1
    assert backed.count == exact.count + steps
    assert backed.best.gamma <= backed.best.gamma_synthesis * (1 + 1e-7)
    assert backed.best.gamma >= 1.365


_SWEEP_RAD_S = np.r_[0.0, np.logspace(-3, 3, 2001)]


def _sweep_norm(G):
    """σ̄(G(jω)) maximized over a dense logarithmic grid (and ω = 0)."""
    response = np.array([np.atleast_2d(G(1j * w)) for w in _SWEEP_RAD_S])
    return float(np.max(np.linalg.norm(response, 2, axis=(1, 2))))


def test_verify_closes_the_loop_and_rejects_bad_ones():
    P = _pc_plant()
    # u = −y/2: x' = −1.5 x + w/2, z = x/2 − w/2: norm 1/2 (at ω → ∞).
    good = hinf_result.verify(P, ct.ss([], [], [], [[-0.5]]), 1, 1, 2.5)
    assert good.gamma_synthesis == 2.5 and isinstance(good.gamma_synthesis, float)
    assert good.gamma == good.norm.value == pytest.approx(_sweep_norm(good.closed_loop), rel=1e-4)
    assert good.gamma == pytest.approx(0.5, rel=1e-6)
    # u = 2y: x' = x + 3w, unstable.
    assert hinf_result.verify(P, ct.ss([], [], [], [[2.0]]), 1, 1, 1.0) is None
    # D22 = 1 and Dk = 1: I − D22 Dk singular, the loop is not well posed.
    ill = ct.ss(-1, [[1, 1]], [[1], [1]], [[0, 1], [1, 1.0]])
    assert hinf_result.verify(ill, ct.ss([], [], [], [[1.0]]), 1, 1, 1.0) is None


def test_optimality_gap():
    def result(gamma, lower):
        return hinf_result.HinfResult(
            K=None,
            gamma=gamma,
            closed_loop=None,
            peak_frequency_rad_s=0.0,
            gamma_synthesis=gamma,
            gamma_bounds=(lower, gamma),
            method="riccati",
            iterations=1,
            assumptions=None,
        )

    assert result(1.1, 1.0).optimality_gap == pytest.approx(0.1, rel=1e-12)
    assert result(1.0, 0.0).optimality_gap == float("inf")


def test_hinfsyn_input_messages():
    P = _pc_plant()
    cases = [
        (dict(method="fast"), "method must be one of auto, riccati, regularized, lmi; got 'fast'"),
        (dict(rel_tol=0.0), "rel_tol must lie in (0, 1), got 0.0"),
        (dict(rel_tol=1.0), "rel_tol must lie in (0, 1), got 1.0"),
        (dict(backoff=1.0), "backoff must lie in [0, 1), got 1.0"),
        (dict(backoff=-0.1), "backoff must lie in [0, 1), got -0.1"),
    ]
    for options, message in cases:
        with pytest.raises(InvalidInputError) as err:
            hinf.hinfsyn(P, 1, 1, **options)
        assert str(err.value) == message
    with pytest.raises(InvalidInputError) as err:
        hinf.hinfsyn(P)
    assert str(err.value) == "nmeas and ncon are required when P is a plain StateSpace"
    bad = ct.ss([[np.nan]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, 0.0]])
    with pytest.raises(InvalidInputError) as err:
        hinf.hinfsyn(bad, 1, 1)
    assert str(err.value) == "the generalized plant's A matrix has non-finite entries"
    bad = ct.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 1.0], [1.0, np.inf]])
    with pytest.raises(InvalidInputError) as err:
        hinf.hinfsyn(bad, 1, 1)
    assert str(err.value) == "the generalized plant's D matrix has non-finite entries"


def test_partitioned_plant_gives_its_channels():
    from types import SimpleNamespace

    P = _pc_plant()
    plant, nmeas, ncon = hinf.plant_and_channels(
        SimpleNamespace(system=P, nmeas=1, ncon=1), None, None
    )
    assert plant is P or plant.nstates == 1
    assert (nmeas, ncon) == (1, 1) and type(nmeas) is int
    _, nmeas, ncon = hinf.plant_and_channels(P, np.int64(1), np.int64(1))
    assert type(nmeas) is int and type(ncon) is int


def test_riccati_synthesis_verifies_on_the_true_plant(example_2_11):
    """The regularized method synthesizes on one plant and verifies on another: here the true
    plant's performance outputs are the design plant's halved, so every verified norm is the
    design loop's halved (S&P Example 2.11: optimum 1.37 on the design plant)."""
    P = example_2_11
    halve = np.diag([0.5, 0.5, 1.0])
    true = ct.ss(P.A, P.B, halve @ P.C, halve @ P.D)
    outcome = hinf_riccati.riccati_synthesis(P, 1, 1, None, 1e-2, 0.0, true_plant=true)
    K = outcome.best.K
    assert outcome.best.gamma == pytest.approx(hinfnorm(true.lft(K, nu=1, ny=1)).value, rel=1e-9)
    assert outcome.best.gamma == pytest.approx(0.5 * hinfnorm(P.lft(K, nu=1, ny=1)).value, rel=1e-6)
    assert outcome.best.gamma >= 0.5 * 1.365  # no loop beats half the published optimum
