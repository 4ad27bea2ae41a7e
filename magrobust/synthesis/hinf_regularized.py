"""H∞ synthesis of singular problems by ε-regularization and the Riccati solver.

A singular plant (D12 without full column rank, D21 without full row rank, or invariant
zeros on the imaginary axis) is made regular by enlarging its channels,

::

    z_ε = [z; ε u; ε x],    w_ε = [w; w_x; w_y],    dx = A x + B1 w + ε w_x + B2 u,
                                                   y = C2 x + D21 w + ε w_y,

so that D12_ε = [D12; εI; 0] has full column rank, D21_ε = [D21, 0, εI] full row rank, and
the rows εI on x and u (columns on w_x, w_y) remove every imaginary-axis zero.  The true
closed loop is a sub-block of the regularized one, so ‖lft(P, K)‖∞ ≤ ‖lft(P_ε, K)‖∞ for every
K: a level achieved on P_ε is achieved on P.  As ε decreases the regularized optimum
decreases towards the singular problem's optimum.

Cost.  A γ level is tested by SLICOT SB10FD on P_ε, the stability of the loop with the
true plant (an eigenvalue computation) and its gain at a few dozen frequencies; SB10FD's
success with a stabilizing controller means ‖lft(P_ε, K)‖∞ < γ in exact arithmetic, so
only the final controller's norm is computed (:func:`magrobust.hinfnorm`, the dominant cost
at 60 states, about as much as 10 SB10FD calls) and checked against its level; when it
fails, the next candidates are verified in turn (see ``_backed_off``).  ε starts at 1e-4 of
the plant data's norm and decreases by factors of 100 (to 1e-8) while the bisection's level
improves by more than 0.1 %; the bisection of each ε starts from the bracket of the
previous one, to 0.2 %, and the last ε is bisected to ``rel_tol``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import slycot

from magrobust.errors import InfeasibleError, SolverError
from magrobust.lti.assumptions import PlantPartition
from magrobust.synthesis.hinf_result import VerifiedController, verify
from magrobust.synthesis.hinf_riccati import (
    balanced,
    bisect,
    is_well_conditioned,
    zero_riccati_solutions,
)

_EPSILON_START = 1e-4
_EPSILON_LARGER = (1e-2, 1e-1)  # tried when nothing works at the start
_EPSILON_MIN = 1e-8
_EPSILON_STEP = 100.0
_IMPROVEMENT = 1e-3
_COARSE_TOL = 2e-3
_NEAR_BACKOFF = 0.005
_MAX_BACKOFF = 0.1
_SAMPLED_POLES = 16  # the least damped poles' frequencies, where a loop's gain peaks


@dataclass(frozen=True)
class RegularizedOutcome:
    """Best verified controller, the ε that gave it and the SB10FD calls made."""

    best: VerifiedController
    epsilon: float
    count: int


@dataclass(frozen=True)
class _Level:
    """An SB10FD controller on P_ε at ``gamma`` whose loop with the true plant is stable.

    ``gamma`` is the level (a bound on the loop's norm in exact arithmetic, not verified).
    """

    K: control.StateSpace
    gamma: float
    rcond: np.ndarray


def regularized_plant(part: PlantPartition, epsilon: float) -> control.StateSpace:
    """The plant P_ε of the module docstring, with D22 as in the true plant."""
    A, B1, B2, C1, C2 = part.A, part.B1, part.B2, part.C1, part.C2
    n, m1, m2 = A.shape[0], B1.shape[1], B2.shape[1]
    p1, p2 = C1.shape[0], C2.shape[0]
    B1e = np.hstack([B1, epsilon * np.eye(n), np.zeros((n, p2))])
    C1e = np.vstack([C1, np.zeros((m2, n)), epsilon * np.eye(n)])
    D11e = np.zeros((p1 + m2 + n, m1 + n + p2))
    D11e[:p1, :m1] = part.D11
    D12e = np.vstack([part.D12, epsilon * np.eye(m2), np.zeros((n, m2))])
    D21e = np.hstack([part.D21, np.zeros((p2, n)), epsilon * np.eye(p2)])
    B = np.hstack([B1e, B2])
    C = np.vstack([C1e, C2])
    D = np.block([[D11e, D12e], [D21e, part.D22]])
    return control.ss(A, B, C, D)


def _data_scale(part: PlantPartition) -> float:
    blocks = (part.A, part.B1, part.B2, part.C1, part.C2, part.D11, part.D12, part.D21)
    return max(max((np.linalg.norm(X, 2) for X in blocks if X.size), default=1.0), 1e-300)


class _Sweep:
    """SB10FD on the balanced P_ε at γ levels, tested by the true loop's stability."""

    def __init__(self, P, nmeas, ncon, part, scale):
        self.P, self.nmeas, self.ncon = P, nmeas, ncon
        self.part, self.scale = part, scale
        self.count = 0
        self.errors = []

    def plant(self, eps):
        return balanced(regularized_plant(self.part, eps * self.scale))

    def test(self, Pe, gamma):
        self.count += 1
        n, m, p = Pe.nstates, Pe.ninputs, Pe.noutputs
        try:
            Ak, Bk, Ck, Dk, rcond = slycot.sb10fd(
                n, m, p, self.ncon, self.nmeas, gamma, Pe.A, Pe.B, Pe.C, Pe.D
            )
        except slycot.exceptions.SlycotError as exc:  # γ too small, or a failed Riccati solve
            self.errors.append(f"SB10FD at γ = {gamma:.6g}: {exc}".splitlines()[0])
            return None
        K = control.ss(Ak, Bk, Ck, Dk)
        with np.errstate(all="ignore"):
            try:
                loop = self.P.lft(K, nu=self.ncon, ny=self.nmeas)
            except ValueError:
                return None
        if not np.all(np.isfinite(loop.A)):
            return None
        poles = np.linalg.eigvals(loop.A) if loop.nstates else np.zeros(0)
        if np.any(poles.real >= 0) or _sampled_gain(loop, poles) > gamma * (1.0 + 1e-7):
            return None
        return _Level(K, float(gamma), np.asarray(rcond))


def _sampled_gain(loop, poles) -> float:
    """max σ̄ of the loop at its least damped poles' frequencies and a log grid: a cheap
    lower bound on its norm, which rejects the controllers SB10FD returns near the singular
    optimum that stabilize but miss the level by orders of magnitude (seen on CM2)."""
    speeds = np.abs(poles)
    speeds = speeds[speeds > 0]
    low, high = (speeds.min(), speeds.max()) if speeds.size else (1.0, 1.0)
    damping = np.abs(poles.real) / np.maximum(np.abs(poles), 1e-300)
    resonant = np.abs(poles.imag[np.argsort(damping)[:_SAMPLED_POLES]])
    omega = np.concatenate(
        [[0.0], np.logspace(np.log10(low) - 1, np.log10(high) + 1, 16), resonant]
    )
    A, B, C, D = loop.A, loop.B, loop.C, loop.D
    identity = np.eye(A.shape[0])
    gain = 0.0
    with np.errstate(all="ignore"):
        for w in np.unique(omega):
            G = D + C @ np.linalg.solve(1j * w * identity - A, B)
            gain = max(gain, np.linalg.norm(G, 2))
    return gain


def _bisect_at(sweep, Pe, bracket, rel_tol):
    """Bisection on one P_ε; from ``bracket`` (lower not achieved on a larger ε) when given."""

    def test(gamma):
        return sweep.test(Pe, gamma)

    if bracket is None:
        lower, upper, best, _ = bisect(test, None, rel_tol)
        return lower, upper, best
    lower, upper = bracket
    low, high, best, _ = bisect(test, (lower, upper), rel_tol)
    while high <= lower * (1.0 + 2.0 * rel_tol) and lower > 1e-12:
        # The lower end is achieved on this ε: widen the bracket downwards.
        lower = lower * 0.1
        try:
            low, high, best, _ = bisect(test, (lower, high * (1.0 + 1e-9)), rel_tol)
        except InfeasibleError:  # not monotone at rounding level: keep what was found
            break
    return low, high, best


def _backed_off(sweep, Pe, best, backoff):
    """Candidates to verify, in order (generated lazily, each costs an SB10FD call).

    First the back-off levels (1 + f)·γ, f = backoff·2^k up to 0.5 %, until one has well
    conditioned Riccati solutions, as the Riccati path does; as ε → 0 they are ill
    conditioned at every level (the singular problem's Riccati solutions do not exist), so
    without one the bisection's own controller comes next, then the levels up to 10 %.
    """
    zero_solutions = zero_riccati_solutions(Pe, sweep.nmeas, sweep.ncon)
    factor, near = backoff, []
    while 0 < factor <= _NEAR_BACKOFF:
        level = sweep.test(Pe, best.gamma * (1.0 + factor))
        factor *= 2.0
        if level is None:
            continue
        if is_well_conditioned(level, Pe, zero_solutions):
            yield level
            break
        near.append(level)
    yield best
    yield from near
    while 0 < factor <= _MAX_BACKOFF:
        level = sweep.test(Pe, best.gamma * (1.0 + factor))
        factor *= 2.0
        if level is not None:
            yield level


def regularized_synthesis(P, nmeas, ncon, rel_tol, backoff) -> RegularizedOutcome:
    """Riccati synthesis on P_ε for decreasing ε; the best loop verified on the true P."""
    part = PlantPartition.from_statespace(balanced(P), nmeas, ncon)
    sweep = _Sweep(P, nmeas, ncon, part, _data_scale(part))
    found = None  # (eps, Pe, lower, upper, best level)
    for eps in (_EPSILON_START, *_EPSILON_LARGER):
        Pe = sweep.plant(eps)
        try:
            lower, upper, best = _bisect_at(sweep, Pe, None, _COARSE_TOL)
        except InfeasibleError as exc:
            sweep.errors.append(str(exc))
            continue
        found = (eps, Pe, lower, upper, best)
        break
    if found is None:
        raise SolverError(
            "the ε-regularized Riccati synthesis found no stabilizing controller for ε in "
            f"[{_EPSILON_START:.0e}, {_EPSILON_LARGER[-1]:.0e}]·‖data‖ "
            f"({sweep.errors[-1] if sweep.errors else ''}); rescale the plant or use "
            "method='lmi'"
        )
    eps = found[0]
    while eps > _EPSILON_MIN * (1.0 + 1e-9):
        eps = max(eps / _EPSILON_STEP, _EPSILON_MIN)
        Pe = sweep.plant(eps)
        _, _, lower, upper, _ = found
        try:
            trial = _bisect_at(sweep, Pe, (lower, upper * (1.0 + 1e-9)), _COARSE_TOL)
        except InfeasibleError:
            break  # the smaller ε is numerically out of reach: keep the larger one
        if trial[1] < upper:
            found = (eps, Pe, *trial)
        if not trial[1] < upper * (1.0 - _IMPROVEMENT):
            break
    eps, Pe, lower, upper, best = found
    if upper > lower * (1.0 + rel_tol):  # the final, fine bisection on the best ε
        try:
            lower, upper, best = _bisect_at(sweep, Pe, (lower, upper * (1.0 + 1e-9)), rel_tol)
        except InfeasibleError:  # SB10FD's success is not monotone in γ at rounding level
            pass
    stable = []
    for level in _backed_off(sweep, Pe, best, backoff):
        verified = verify(P, level.K, nmeas, ncon, level.gamma)
        if verified is not None and verified.gamma <= level.gamma * (1.0 + 1e-7):
            return RegularizedOutcome(verified, float(eps * sweep.scale), sweep.count)
        if verified is not None:
            stable.append(verified)
    if stable:  # stable loops above their SB10FD level: still verified controllers
        best_loop = min(stable, key=lambda v: v.gamma)
        return RegularizedOutcome(best_loop, float(eps * sweep.scale), sweep.count)
    raise SolverError(
        f"the ε-regularized Riccati controllers (ε = {eps:.0e}·‖data‖, γ ≈ {upper:.6g}) gave "
        "no stable loop with the true plant when verified; use method='lmi'"
    )
