"""Property tests of hinfsyn on seeded random plants: the reported γ is the loop's H∞ norm.

Independent reference for each closed loop: the larger of python-control's
``norm(sys, "inf")`` (0.10, SLICOT AB13DD on the loop as python-control builds it) and a
dense frequency sweep of python-control's own frequency response, refined around its peaks
by a bounded scalar search.  The returned γ must equal that reference to 1e-6 relative, the
gain at the returned peak frequency must be γ, and the proved lower bound must lie below
the γ of the returned controller and of one from SLICOT SB10FD called directly.
"""

import control as ct
import numpy as np
import pytest
import slycot
from _hinf_reference import gain, independent_norm

from magrobust import hinfsyn
from magrobust.errors import SolverError

SEED = 20261217
N_RICCATI = 1000
N_LMI = 1000
REL_TOL = 1e-6


def random_regular_plants(count, seed):
    """Plants with 1–4 states, w ∈ ℝ², z ∈ ℝ², u, y scalar; D12, D21 of full rank, D22 = 0."""
    rng = np.random.default_rng(seed)
    plants = []
    for _ in range(count):
        n = int(rng.integers(1, 5))
        A = rng.normal(size=(n, n))
        B = rng.normal(size=(n, 3))
        C = rng.normal(size=(3, n))
        D = 0.3 * rng.normal(size=(3, 3))
        D[2, 2] = 0.0
        D[0, 2] += 1.0  # D12 = [1 + ·; ·]
        D[2, 0] += 1.0  # D21 = [1 + ·, ·]
        plants.append(ct.ss(A, B, C, D))
    return plants


def _check(P, result):
    problems = []
    closed_loop = P.lft(result.K, nu=1, ny=1)
    if not np.all(np.linalg.eigvals(closed_loop.A).real < 0):
        return ["closed loop unstable"]
    reference = independent_norm(closed_loop)
    # A realization whose A has condition κ gives its frequency response only to about κ·eps
    # relative (the DC gain C A⁻¹ B in particular), whichever code evaluates it; seen: a loop
    # with κ = 3.5e10 (κ·eps = 7.7e-6) whose two norms differ by 2.1e-5 with one BLAS kernel
    # and by 3e-8 with another.  Below that level 1e-6 holds.
    tolerance = max(REL_TOL, 10 * np.finfo(float).eps * np.linalg.cond(closed_loop.A))
    if abs(result.gamma - reference) > tolerance * reference:
        problems.append(f"γ {result.gamma:.10g} vs independent {reference:.10g}")
    at_peak = float(gain(closed_loop, result.peak_frequency_rad_s)[0])
    if abs(at_peak - result.gamma) > tolerance * result.gamma:
        problems.append(f"σ̄ at the peak {result.peak_frequency_rad_s:.6g} rad/s is {at_peak:.10g}")
    if result.gamma_bounds[0] > result.gamma:
        problems.append(f"lower bound {result.gamma_bounds[0]:.10g} above γ")
    return problems


def _run(method, plants, refused=None):
    """Wrong numbers found; a SolverError (no controller, said so) is collected in ``refused``
    when given, else it fails the test."""
    failures = []
    for index, P in enumerate(plants):
        try:
            result = hinfsyn(P, 1, 1, method=method, prove_lower_bound=False)
        except SolverError as error:
            if refused is None:
                raise
            refused.append(f"plant {index}: {error}")
            continue
        problems = _check(P, result)
        if problems:
            failures.append(f"plant {index} ({P.nstates} states): {'; '.join(problems)}")
    return failures


@pytest.mark.slow
def test_riccati_gamma_is_the_independently_computed_norm():
    failures = _run("riccati", random_regular_plants(N_RICCATI, SEED))
    assert not failures, f"{len(failures)} of {N_RICCATI}: " + " | ".join(failures[:5])


@pytest.mark.slow
def test_lmi_gamma_is_the_independently_computed_norm():
    # The LMI path may refuse (SolverError: no controller reconstructed from an
    # ill-conditioned SDP, e.g. γ_opt ≈ 7e4) but never report a wrong γ; refusals stay rare.
    refused = []
    failures = _run("lmi", random_regular_plants(N_LMI, SEED + 1), refused=refused)
    assert not failures, f"{len(failures)} of {N_LMI}: " + " | ".join(failures[:5])
    assert len(refused) <= N_LMI // 100, f"{len(refused)} refused: " + " | ".join(refused[:5])


def independent_controller_norm(P, gamma):
    """Norm of a controller from SLICOT SB10FD called directly (slycot 0.7) at the first of
    γ·(1.001, 1.01, 1.1, 2, 10) whose loop is stable, by the independent reference.

    (python-control's hinfsyn, SLICOT SB10AD, starts at γ = 1e100 and took 600 s on one of
    these plants on a loaded machine; this is as independent of magrobust's bisection.)
    """
    for factor in (1.001, 1.01, 1.1, 2.0, 10.0):
        try:
            Ak, Bk, Ck, Dk, _ = slycot.sb10fd(
                P.nstates, 3, 3, 1, 1, gamma * factor, P.A, P.B, P.C, P.D
            )
        except slycot.exceptions.SlycotError:
            continue
        closed_loop = P.lft(ct.ss(Ak, Bk, Ck, Dk), nu=1, ny=1)
        if np.all(np.linalg.eigvals(closed_loop.A).real < 0):
            return independent_norm(closed_loop)
    return np.inf


@pytest.mark.parametrize("index", range(12))
def test_proved_lower_bound_lies_below_independent_controllers(index):
    # An independent controller (SB10FD called directly); no proved lower bound may exceed
    # the norm it achieves, nor the γ of our own controller.
    P = random_regular_plants(12, SEED + 2)[index]
    result = hinfsyn(P, 1, 1)
    independent = independent_controller_norm(P, result.gamma_bounds[1])
    assert np.isfinite(independent)
    assert result.gamma_bounds[0] <= min(result.gamma, independent)
    assert "certified infeasible" in result.lower_bound_proof or result.gamma_bounds[0] == 0
    assert not _check(P, result)
