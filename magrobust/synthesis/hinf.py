"""H∞ controller synthesis (MATLAB ``hinfsyn``): Riccati γ-bisection through slycot, or LMIs.

Conventions follow python-control: measurements are the last ``nmeas`` outputs of the plant,
controls the last ``ncon`` inputs, and the closed loop is ``P.lft(K, nu=ncon, ny=nmeas)``
(u = K y, as MATLAB's ``lft(P, K)``).

Methods.  ``"riccati"`` (regular problems): γ-bisection on SLICOT SB10FD, every candidate
verified (:mod:`magrobust.synthesis.hinf_riccati`).  ``"regularized"`` (singular problems,
the default for them): the same on an ε-regularized plant whose closed-loop norm bounds the
true one, ε decreased while γ improves (:mod:`magrobust.synthesis.hinf_regularized`).
``"lmi"``: the Gahinet–Apkarian LMI with controller reconstruction
(:mod:`magrobust.synthesis.hinf_lmi`).

What is reported.  ``gamma`` is the H∞ norm of the returned controller's closed loop with
the true plant, recomputed by :func:`magrobust.hinfnorm` (AB13DD, cross-checked), with its
peak frequency.  ``gamma_bounds[0]`` is a *proved* lower bound: a level at which the
projected H∞ LMIs, relaxed by a margin, are certified infeasible
(:mod:`magrobust.synthesis.hinf_lmi_bound`); a γ level where a solver merely failed, or
where the central controller did not verify, is never reported as infeasible.  When no level
could be proved, the lower bound is 0 and ``lower_bound_proof`` says so.  When ``gamma`` is
more than 1 % above the lower bound, ``note`` says how far and why.

Why not python-control's ``hinfsyn``: it starts SLICOT's SB10AD at γ = 1e100 (slow on
infeasible or badly scaled problems), offers no γ bracket or tolerance, and trusts the γ
that SB10AD returns, which is known to be wrong on some problems with D11 ≠ 0.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from magrobust._blas import single_threaded_blas
from magrobust.errors import InvalidInputError, PlantAssumptionError, SolverError
from magrobust.lti.assumptions import PlantPartition, check_channel_counts, check_hinf_assumptions
from magrobust.lti.norms import as_statespace, hinfnorm
from magrobust.synthesis import hinf_lmi_bound
from magrobust.synthesis.hinf_lmi import lmi_synthesis
from magrobust.synthesis.hinf_regularized import regularized_synthesis
from magrobust.synthesis.hinf_result import HinfResult, VerifiedController
from magrobust.synthesis.hinf_riccati import balanced, riccati_synthesis

__all__ = ["HinfResult", "hinfsyn", "plant_and_channels"]

_METHODS = ("auto", "riccati", "regularized", "lmi")
_LMI_MAX_STATES = 12  # singular "auto" problems also try the (slower) LMI controller up to here
_GAP_NOTE = 0.01
_SINGULAR_BACKOFF = 0.002
_PROOF_MAX_STATES = 12  # the proof's SDP costs ~n⁶ (seconds per level at 20 states)
_SDP_TIME_LIMIT_S = 5.0  # wall time per Clarabel solve of the projected LMIs (a bounded-time check)
_PROOF_BUDGET_S = 3.0  # CPU s: no new proof level after this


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
    prove_lower_bound: bool | None = None,
) -> HinfResult:
    """Synthesize an H∞ controller that minimizes ‖lft(P, K)‖∞ (MATLAB ``hinfsyn``).

    Parameters
    ----------
    P : control.StateSpace or PartitionedPlant
        Continuous-time generalized plant; measurements are the last ``nmeas`` outputs and
        controls the last ``ncon`` inputs.
    nmeas, ncon : int, optional
        Number of measurements and controls (taken from ``P`` when it is partitioned).
    method : {"auto", "riccati", "regularized", "lmi"}
        ``"riccati"``: γ-bisection on SLICOT SB10FD; needs a regular problem (D12 full
        column rank, D21 full row rank, no imaginary-axis zeros).  ``"regularized"``: the
        same on an ε-regularized plant, for singular problems.  ``"lmi"``: the
        Gahinet–Apkarian LMI with cvxpy + Clarabel.  ``"auto"`` picks Riccati when the
        problem is regular; otherwise the regularized Riccati, and on small plants (up to
        12 states) also the LMI, keeping the better verified controller.
    gamma_range : (float, float), optional
        Bracket ``(lower, upper)`` for the Riccati bisection; the upper end must be
        achieved, else :class:`InfeasibleError` is raised after one test.  By default the
        bracket is found by decades from γ = 1.
    rel_tol : float
        Relative width of the final bisection bracket (default 1e-3).
    backoff : float
        Relative suboptimality of the returned controller (see
        :mod:`magrobust.synthesis.hinf_riccati`).
    cross_check : bool
        Also solve with the other method and record its γ in ``cross_check_gamma``.
    prove_lower_bound : bool, optional
        Prove ``gamma_bounds[0]`` with the projected H∞ LMIs (up to 10 SDP solves).  By
        default only for plants of at most 12 states, where the SDPs are cheap (the D-K
        iteration calls hinfsyn on larger D-scaled plants many times and needs no bound);
        without a proof the lower bound is 0 and ``note`` says so.

    Returns
    -------
    HinfResult
    """
    P, nmeas, ncon = plant_and_channels(P, nmeas, ncon)
    if method not in _METHODS:
        raise InvalidInputError(f"method must be one of {', '.join(_METHODS)}; got {method!r}")
    if not (0 < rel_tol < 1):
        raise InvalidInputError(f"rel_tol must lie in (0, 1), got {rel_tol!r}")
    if not (0 <= backoff < 1):
        raise InvalidInputError(f"backoff must lie in [0, 1), got {backoff!r}")
    assumptions = check_hinf_assumptions(P, nmeas, ncon)
    if not assumptions.stabilizing_controller_exists:
        raise PlantAssumptionError(assumptions.failures)
    if method == "riccati" and not assumptions.regular:
        raise PlantAssumptionError(assumptions.failures)
    if method == "auto":
        method = "riccati" if assumptions.regular else "regularized"
    part = PlantPartition.from_statespace(balanced(P), nmeas, ncon)
    optimum = None
    if method == "riccati":
        outcome = riccati_synthesis(P, nmeas, ncon, gamma_range, rel_tol, backoff)
        best, count = outcome.best, outcome.count
        # The bisection's last level not achieved is where a proof is most likely to be tight.
        start, upper = outcome.bracket[0] / (1.0 - 1e-4), outcome.bracket[1]
    elif method == "regularized":
        best, count, optimum = _singular(P, nmeas, ncon, rel_tol, backoff, part)
        start = upper = best.gamma
    else:
        lmi = lmi_synthesis(P, nmeas, ncon, backoff=backoff)
        best, count, optimum = lmi.best, lmi.count, lmi.optimum
        start = upper = best.gamma
    if optimum is not None and 0 < optimum < start:
        start = optimum  # a proof just below the LMI optimum is the tightest one can hope for
    result = _result(P, nmeas, ncon, best, method, count, assumptions, optimum, upper)
    if prove_lower_bound is None:
        prove_lower_bound = P.nstates <= _PROOF_MAX_STATES
    if prove_lower_bound:
        result = _with_lower_bound(result, part, start)
    if result.lmi_optimum is not None and result.lmi_optimum > 0:
        result = replace(result, lmi_optimum_gap=result.gamma / result.lmi_optimum - 1.0)
    result = replace(result, note=_note(result, prove_lower_bound, P.nstates))
    if cross_check:
        other = "lmi" if method != "lmi" else ("riccati" if assumptions.regular else "regularized")
        check = hinfsyn(
            P, nmeas, ncon, method=other, rel_tol=rel_tol, backoff=0.0, prove_lower_bound=False
        )
        result = replace(result, cross_check_gamma=check.gamma)
    return result


def _singular(P, nmeas, ncon, rel_tol, backoff, part):
    """Regularized Riccati; on small plants also the LMI optimum, and the LMI controller when
    the regularized one is more than 1 % above that optimum (or failed)."""
    best, count, optimum = None, 0, None
    try:
        # The regularization keeps the Riccati solutions bounded: start the back-off low.
        outcome = regularized_synthesis(P, nmeas, ncon, rel_tol, min(backoff, _SINGULAR_BACKOFF))
        best, count = outcome.best, outcome.count
    except SolverError:
        if P.nstates > _LMI_MAX_STATES:
            raise
    if P.nstates <= _LMI_MAX_STATES:
        optimum = _optimum_or_none(part)
        count += 1
        # The LMI controller only where the optimum was solved and is more than 1 % lower
        # (without an optimum its SDP fails too, at seconds of cost).
        if best is None or (optimum is not None and best.gamma > (1.0 + _GAP_NOTE) * optimum):
            try:
                lmi = lmi_synthesis(P, nmeas, ncon, backoff=backoff)
            except SolverError:
                if best is None:
                    raise
            else:
                count += lmi.count
                optimum = lmi.optimum if optimum is None else optimum
                if best is None or lmi.best.gamma < best.gamma:
                    best = lmi.best
    return best, count, optimum


def _optimum_or_none(part):
    try:
        return hinf_lmi_bound.lmi_optimum(part, time_limit_s=_SDP_TIME_LIMIT_S)
    except SolverError:
        return None


def _result(P, nmeas, ncon, best, method, count, assumptions, optimum, upper) -> HinfResult:
    # The controller may come from a balanced or regularized plant; every method verified
    # its loop with P itself (hinfnorm), which at 60 states costs seconds: reused here.
    closed_loop = best.closed_loop
    norm = best.norm if isinstance(best, VerifiedController) else hinfnorm(closed_loop)
    return HinfResult(
        K=best.K,
        gamma=norm.value,
        closed_loop=closed_loop,
        peak_frequency_rad_s=norm.peak_frequency_rad_s,
        gamma_synthesis=best.gamma_synthesis,
        gamma_bounds=(0.0, min(norm.value, upper)),
        method=method,
        iterations=count,
        assumptions=assumptions,
        lower_bound_proof="not attempted",
        lmi_optimum=optimum,
    )


def _with_lower_bound(result: HinfResult, part, start: float) -> HinfResult:
    start = min(start, result.gamma) if start > 0 else result.gamma
    bound = hinf_lmi_bound.prove_lower_bound(
        part, start, time_limit_s=_SDP_TIME_LIMIT_S, budget_s=_PROOF_BUDGET_S
    )
    return replace(
        result,
        gamma_bounds=(min(bound.value, result.gamma), result.gamma_bounds[1]),
        lower_bound_proof=bound.proof,
        iterations=result.iterations + bound.solves,
    )


def _note(result: HinfResult, proved: bool, nstates: int) -> str:
    """How far γ is from the LMI optimum and from the proved lower bound, and why."""
    gamma, lower, optimum = result.gamma, result.gamma_bounds[0], result.lmi_optimum
    parts = []
    if optimum is not None and gamma > (1.0 + _GAP_NOTE) * optimum:
        parts.append(
            f"γ is {gamma / optimum - 1:.1%} above the LMI optimum {optimum:.6g} (an SDP solver "
            "output): no controller nearer to it could be reconstructed and verified"
        )
    elif optimum is not None and gamma < optimum * (1.0 - 1e-6):
        parts.append(
            f"the LMI optimum {optimum:.6g} (an SDP solver output) lies above this achieved γ, "
            "so that solve was inaccurate (a badly scaled SDP); it is no reference here"
        )
    elif optimum is None and result.method == "regularized":
        parts.append(
            "the LMI optimum was not computed ("
            + (
                f"more than {_LMI_MAX_STATES} states: its SDP costs ~n⁶"
                if nstates > _LMI_MAX_STATES
                else "Clarabel failed on it"
            )
            + "), so how far γ is from the optimum is not known"
        )
    if not proved:
        parts.append(
            f"no lower bound was proved (prove_lower_bound=False, or more than "
            f"{_PROOF_MAX_STATES} states)"
        )
    elif lower == 0:
        parts.append(
            "no level below γ could be proved infeasible (no Farkas certificate of Clarabel "
            "at the levels tried passed the re-check), so gamma_bounds[0] is 0"
        )
    elif gamma > (1.0 + _GAP_NOTE) * lower:
        parts.append(
            f"γ is {gamma / lower - 1:.1%} above the proved lower bound {lower:.6g}: "
            "infeasibility was certified only that far below, so the optimum lies in between"
        )
    return "; ".join(parts)
