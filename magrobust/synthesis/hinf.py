"""H∞ controller synthesis (MATLAB ``hinfsyn``): Riccati γ-bisection through slycot, or LMIs.

Conventions follow python-control: measurements are the last ``nmeas`` outputs of the plant,
controls the last ``ncon`` inputs, and the closed loop is ``P.lft(K, nu=ncon, ny=nmeas)``
(u = K y, as MATLAB's ``lft(P, K)``).

Why not python-control's ``hinfsyn``: it starts SLICOT's SB10AD at γ = 1e100 (slow on
infeasible or badly scaled problems), offers no γ bracket or tolerance, and trusts the γ
that SB10AD returns, which is known to be wrong on some problems with D11 ≠ 0. Here every
candidate γ is tested with SB10FD (one controller at a fixed γ) and accepted only when the
resulting closed loop is stable and its H∞ norm, recomputed with AB13DD, is at most γ. The
returned ``gamma`` is that recomputed norm: a value the returned controller achieves.

Near the optimum the central controller becomes ill-conditioned (fast poles, large gains,
badly conditioned Riccati solutions). The final controller is therefore computed at
``gamma_synthesis = (1 + backoff) · γ_feasible``, with ``backoff`` (default 1 %; the D-K
iteration uses 0.2 %) doubled until the Riccati condition estimates exceed ``1e-12`` (an
estimate of exactly 0 for a Riccati solution that is zero by the plant's structure does not
count) and the controller is no faster than 1e4 times the plant's own dynamics, at most up to
the first level ≥ 10 %.  A level that fails verification keeps the controller in hand, and
ends the search when that one already meets both (backing off further would only worsen its
norm).  Pass ``backoff=0`` to take the bisection result as it is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import control
import numpy as np
import slycot

from magrobust._blas import single_threaded_blas
from magrobust.errors import InfeasibleError, InvalidInputError, PlantAssumptionError, SolverError
from magrobust.lti.assumptions import (
    HinfAssumptions,
    check_channel_counts,
    check_hinf_assumptions,
)
from magrobust.lti.norms import as_statespace, hinfnorm, is_stable

_GAMMA_MAX = 1e12
_GAMMA_MIN = 1e-12
_RCOND_MIN = 1e-12
_SPEED_RATIO_MAX = 1e4


@dataclass(frozen=True)
class HinfResult:
    """Result of :func:`hinfsyn`.

    Attributes
    ----------
    K : control.StateSpace
        The controller, u = K y.
    gamma : float
        H∞ norm of ``closed_loop``, recomputed (the γ the controller achieves).
    closed_loop : control.StateSpace
        ``P.lft(K)``, from the exogenous inputs w to the performance outputs z.
    peak_frequency_rad_s : float
        Where the closed-loop gain peaks.
    gamma_synthesis : float
        The γ at which the controller was computed (≥ ``gamma``).
    gamma_bounds : tuple of float
        ``(lower, upper)``: the bisection's last infeasible and feasible γ; the optimal γ
        lies in between (``lower`` is 0 when no infeasible γ was met).
    method : str
        ``"riccati"`` or ``"lmi"``.
    iterations : int
        Number of γ values tested.
    assumptions : HinfAssumptions
        The preconditions checked before synthesis.
    cross_check_gamma : float or None
        The γ of the other method, when ``cross_check=True``.
    """

    K: control.StateSpace
    gamma: float
    closed_loop: control.StateSpace
    peak_frequency_rad_s: float
    gamma_synthesis: float
    gamma_bounds: tuple[float, float]
    method: str
    iterations: int
    assumptions: HinfAssumptions = field(repr=False)
    cross_check_gamma: float | None = None


def plant_and_channels(P, nmeas, ncon):
    """Accept a StateSpace (with nmeas, ncon) or a partitioned plant (``.system``, ...)."""
    if hasattr(P, "system") and hasattr(P, "nmeas") and hasattr(P, "ncon"):
        nmeas = P.nmeas if nmeas is None else nmeas
        ncon = P.ncon if ncon is None else ncon
        P = P.system
    P = as_statespace(P, what="the generalized plant P")
    if nmeas is None or ncon is None:
        raise InvalidInputError("nmeas and ncon are required when P is a plain StateSpace")
    if P.isdtime(strict=True):
        raise InvalidInputError(
            "hinfsyn designs continuous-time controllers; give a continuous plant and "
            "discretize the controller afterwards with c2d"
        )
    for name, X in (("A", P.A), ("B", P.B), ("C", P.C), ("D", P.D)):
        if not np.all(np.isfinite(np.asarray(X, dtype=float))):
            raise InvalidInputError(f"the generalized plant's {name} matrix has non-finite entries")
    check_channel_counts(P.ninputs, P.noutputs, nmeas, ncon)
    return P, int(nmeas), int(ncon)


def _balanced(P: control.StateSpace) -> control.StateSpace:
    """Diagonal state scaling that balances [A B; C 0] (SLICOT TB01ID).

    Scaling A alone (LAPACK gebal) is not enough: D-scaled plants mix slow and fast modes
    with very different input/output gains, and SB10FD's Riccati solves then fail.
    """
    if P.nstates == 0:
        return P
    n, m, p = P.nstates, P.ninputs, P.noutputs
    A, B, C = (np.array(X, dtype=float) for X in (P.A, P.B, P.C))
    _, A, B, C, _ = slycot.tb01id(n, m, p, 0.0, A, B, C, job="A")
    return control.ss(A, B, C, P.D)


@dataclass(frozen=True)
class _Candidate:
    K: control.StateSpace
    closed_loop: control.StateSpace
    gamma: float
    peak_frequency_rad_s: float
    rcond: np.ndarray
    gamma_synthesis: float


def _riccati_controller(P: control.StateSpace, nmeas: int, ncon: int, gamma: float):
    """SB10FD at fixed γ; returns the candidate when verified, None when γ is not achieved."""
    n, m, p = P.nstates, P.ninputs, P.noutputs
    try:
        Ak, Bk, Ck, Dk, rcond = slycot.sb10fd(n, m, p, ncon, nmeas, gamma, P.A, P.B, P.C, P.D)
    except slycot.exceptions.SlycotArithmeticError as exc:
        if exc.info in (6, 7, 8):  # γ too small, or a Riccati equation without a solution
            return None
        raise SolverError(f"SLICOT SB10FD failed at γ = {gamma:.6g}: {exc}") from exc
    K = control.ss(Ak, Bk, Ck, Dk)
    return _verified(P, K, nmeas, ncon, gamma, np.asarray(rcond))


def _verified(P, K, nmeas, ncon, gamma, rcond):
    closed_loop = P.lft(K, nu=ncon, ny=nmeas)
    if not is_stable(closed_loop):
        return None
    norm = hinfnorm(closed_loop)
    if not norm.value <= gamma * (1.0 + 1e-7):
        return None
    return _Candidate(K, closed_loop, norm.value, norm.peak_frequency_rad_s, rcond, gamma)


def _zero_riccati_solutions(P: control.StateSpace, nmeas: int, ncon: int) -> np.ndarray:
    """Which of SB10FD's X and Y Riccati solutions are zero by the plant's structure.

    Y = 0 when D21 is square and A − B1 D21⁻¹ C2 is stable (the measurements reveal the
    disturbances, as in S/KS mixed sensitivity); dually X = 0 when D12 is square and
    A − B2 D12⁻¹ C1 is stable.  SB10FD then reports that equation's condition estimate as
    exactly 0, which is no estimate rather than ill-conditioning.
    """
    nw, nz = P.ninputs - ncon, P.noutputs - nmeas
    A, B1, B2 = P.A, P.B[:, :nw], P.B[:, nw:]
    C1, C2 = P.C[:nz], P.C[nz:]
    D12, D21 = P.D[:nz, nw:], P.D[nz:, :nw]

    def zero(B, D, C):
        if D.shape[0] != D.shape[1] or np.linalg.matrix_rank(D) < D.shape[0]:
            return False
        return bool(np.all(np.linalg.eigvals(A - B @ np.linalg.solve(D, C)).real < 0))

    return np.array([zero(B2, D12, C1), zero(B1, D21, C2)])


def _is_well_conditioned(candidate: _Candidate, P: control.StateSpace, zero_solutions) -> bool:
    riccati_rcond = candidate.rcond[2:]
    if np.any((riccati_rcond < _RCOND_MIN) & ~(zero_solutions & (riccati_rcond == 0.0))):
        return False
    if candidate.K.nstates == 0:
        return True
    plant_speed = max(np.max(np.abs(np.linalg.eigvals(P.A))) if P.nstates else 0.0, 1.0)
    k_speed = np.max(np.abs(np.linalg.eigvals(candidate.K.A)))
    return k_speed <= _SPEED_RATIO_MAX * plant_speed


def _bisect(test, gamma_range, rel_tol):
    """Bisection in log γ. ``test(γ)`` returns a candidate or None; returns bounds and count."""
    count = 0
    if gamma_range is not None:
        lower, upper = (float(g) for g in gamma_range)
        if not (0 <= lower < upper and math.isfinite(upper)):
            raise InvalidInputError(
                f"gamma_range must satisfy 0 <= lower < upper < inf, got {gamma_range!r}"
            )
        best = test(upper)
        count += 1
        if best is None:
            raise InfeasibleError(
                f"the γ bracket [{lower:.6g}, {upper:.6g}] is infeasible: no stabilizing "
                f"controller achieves γ = {upper:.6g}; raise the upper end of gamma_range"
            )
    else:
        lower, upper, best = 0.0, 1.0, None
        while best is None:  # expand upwards by decades until feasible
            best = test(upper)
            count += 1
            if best is None:
                lower, upper = upper, upper * 10.0
                if upper > _GAMMA_MAX:
                    raise InfeasibleError(
                        f"no controller achieves γ ≤ {_GAMMA_MAX:.0e}: the problem is "
                        "practically infeasible (check the weights and the plant's scaling)"
                    )
    # Tighten: the verified closed-loop norm is itself a feasible level.
    upper = min(upper, best.gamma)
    if lower == 0.0:
        lower = upper
        while lower > _GAMMA_MIN:  # find an infeasible level by decades
            lower /= 10.0
            candidate = test(lower)
            count += 1
            if candidate is None:
                break
            best, upper = candidate, min(lower, candidate.gamma)
        else:
            return 0.0, upper, best, count
    while upper > lower * (1.0 + rel_tol):
        mid = math.sqrt(lower * upper)
        candidate = test(mid)
        count += 1
        if candidate is None:
            lower = mid
        else:
            best, upper = candidate, min(mid, candidate.gamma)
    return lower, upper, best, count


@single_threaded_blas
def hinfsyn(
    P,
    nmeas: int | None = None,
    ncon: int | None = None,
    *,
    method: str = "auto",
    gamma_range: tuple[float, float] | None = None,
    rel_tol: float = 1e-3,
    backoff: float = 0.01,
    cross_check: bool = False,
) -> HinfResult:
    """Synthesize an H∞ controller that minimizes ‖lft(P, K)‖∞ (MATLAB ``hinfsyn``).

    Parameters
    ----------
    P : control.StateSpace or PartitionedPlant
        Continuous-time generalized plant; measurements are the last ``nmeas`` outputs and
        controls the last ``ncon`` inputs.
    nmeas, ncon : int, optional
        Number of measurements and controls (taken from ``P`` when it is partitioned).
    method : {"auto", "riccati", "lmi"}
        ``"riccati"``: γ-bisection on SLICOT SB10FD; needs a regular problem (D12 full
        column rank, D21 full row rank, no imaginary-axis zeros). ``"lmi"``: the
        Gahinet–Apkarian LMI with cvxpy + Clarabel, also for singular problems. ``"auto"``
        picks Riccati when the problem is regular and LMI otherwise.
    gamma_range : (float, float), optional
        Bracket ``(lower, upper)`` for γ; the upper end must be feasible, else
        :class:`InfeasibleError` is raised after one test. By default the bracket is found
        by decades from γ = 1.
    rel_tol : float
        Relative width of the final γ bracket (default 1e-3).
    backoff : float
        Relative suboptimality of the returned controller (see module docstring).
    cross_check : bool
        Also solve with the other method and record its γ in ``cross_check_gamma``.

    Returns
    -------
    HinfResult
    """
    P, nmeas, ncon = plant_and_channels(P, nmeas, ncon)
    if method not in ("auto", "riccati", "lmi"):
        raise InvalidInputError(f"method must be 'auto', 'riccati' or 'lmi', got {method!r}")
    if not (0 < rel_tol < 1):
        raise InvalidInputError(f"rel_tol must lie in (0, 1), got {rel_tol!r}")
    if not (0 <= backoff < 1):
        raise InvalidInputError(f"backoff must lie in [0, 1), got {backoff!r}")
    assumptions = check_hinf_assumptions(P, nmeas, ncon)
    if not assumptions.stabilizing_controller_exists:
        raise PlantAssumptionError(assumptions.failures)
    if method == "auto":
        method = "riccati" if assumptions.regular else "lmi"
    if method == "lmi":
        from magrobust.synthesis.hinf_lmi import hinfsyn_lmi

        result = hinfsyn_lmi(P, nmeas, ncon, backoff=backoff, assumptions=assumptions)
        other = "riccati" if assumptions.regular else None
    else:
        if not assumptions.regular:
            raise PlantAssumptionError(assumptions.failures)
        result = _hinfsyn_riccati(P, nmeas, ncon, gamma_range, rel_tol, backoff, assumptions)
        other = "lmi"
    if cross_check and other is not None:
        check = hinfsyn(P, nmeas, ncon, method=other, rel_tol=rel_tol, backoff=0.0)
        result = replace(result, cross_check_gamma=check.gamma)
    return result


def _hinfsyn_riccati(P, nmeas, ncon, gamma_range, rel_tol, backoff, assumptions) -> HinfResult:
    Pb = _balanced(P)

    def test(gamma):
        return _riccati_controller(Pb, nmeas, ncon, gamma)

    lower, upper, best, count = _bisect(test, gamma_range, rel_tol)
    zero_solutions = _zero_riccati_solutions(Pb, nmeas, ncon)
    factor = backoff
    while factor > 0:
        candidate = test(upper * (1.0 + factor))
        count += 1
        if candidate is not None:
            best = candidate
        # A level that fails verification (ill-conditioned Riccati there) keeps the controller
        # in hand; stop once that one is well conditioned, or at the first level ≥ 10 %.
        if _is_well_conditioned(best, Pb, zero_solutions) or factor >= 0.1:
            break
        factor *= 2.0
    # The controller is designed on the balanced realization; its I/O map is that of P.
    closed_loop = P.lft(best.K, nu=ncon, ny=nmeas)
    norm = hinfnorm(closed_loop)
    return HinfResult(
        K=best.K,
        gamma=norm.value,
        closed_loop=closed_loop,
        peak_frequency_rad_s=norm.peak_frequency_rad_s,
        gamma_synthesis=best.gamma_synthesis,
        gamma_bounds=(lower, upper),
        method="riccati",
        iterations=count,
        assumptions=assumptions,
    )
