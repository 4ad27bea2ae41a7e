"""The optimal H∞ level by the projected (elimination) LMIs, and a proof of a lower bound.

Gahinet & Apkarian (1994, *Int. J. Robust Nonlinear Control* 4, Thm 4.3): a stabilizing
controller with ‖lft(P, K)‖∞ < γ exists if and only if there are symmetric R, S with

::

    W_Rᵀ ⎡AR+RAᵀ  RC1ᵀ  B1 ⎤ W_R ≺ 0,   W_Sᵀ ⎡AᵀS+SA  SB1  C1ᵀ⎤ W_S ≺ 0,   ⎡R  I⎤ ⪰ 0,
         ⎢C1R     −γI   D11⎥                 ⎢B1ᵀS    −γI  D11ᵀ⎥              ⎣I  S⎦
         ⎣B1ᵀ     D11ᵀ  −γI⎦                 ⎣C1      D11  −γI ⎦

W_R = diag(N_R, I), W_S = diag(N_S, I), the columns of N_R and N_S bases of the null spaces of
[B2ᵀ D12ᵀ] and [C2 D21].  No rank condition on D12 or D21 is needed, D22 plays no role (it
is removed by loop shifting), and the only unknowns are R and S: n(n+1) scalars, against
about 3n² for the LMI with the controller's variables.

Two uses.  ``lmi_optimum`` minimizes γ over the non-strict version of these LMIs, which
relaxes the strict ones, so its optimum is at most the optimal γ (an optimizer output, to
the solver's tolerance).  ``prove_lower_bound`` proves a level γ₀ infeasible: the same
LMIs at γ = γ₀, relaxed further by a margin (each ≺ 0 replaced by ⪯ η·I), are declared
infeasible by Clarabel's Farkas certificate (status ``infeasible``, not a failure), so no
controller achieves ‖lft(P, K)‖∞ < γ₀.  Levels below the optimum are tried until one is
proved.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.linalg

from magrobust.errors import SolverError
from magrobust.lti.assumptions import PlantPartition

_RELAX = 1e-9  # margin η, relative to the scale of the LMI data
_PROOF_STEPS = (1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 0.6)  # γ₀ = start · (1 − step)


@dataclass(frozen=True)
class LowerBound:
    """A proved lower bound on the optimal γ and how it was proved."""

    value: float
    proof: str
    solves: int


def _null_basis(M: np.ndarray) -> np.ndarray:
    return scipy.linalg.null_space(M, rcond=1e-10)


def _projected_lmis(part: PlantPartition, R, S, gamma, relax: float):
    A, B1, B2, C1, C2 = part.A, part.B1, part.B2, part.C1, part.C2
    D11, D12, D21 = part.D11, part.D12, part.D21
    n, m1, p1 = A.shape[0], B1.shape[1], C1.shape[0]
    N_R = _null_basis(np.hstack([B2.T, D12.T]))
    N_S = _null_basis(np.hstack([C2, D21]))
    W_R = scipy.linalg.block_diag(N_R, np.eye(m1))
    W_S = scipy.linalg.block_diag(N_S, np.eye(p1))
    M_R = cp.bmat(
        [
            [A @ R + R @ A.T, R @ C1.T, B1],
            [C1 @ R, -gamma * np.eye(p1), D11],
            [B1.T, D11.T, -gamma * np.eye(m1)],
        ]
    )
    M_S = cp.bmat(
        [
            [A.T @ S + S @ A, S @ B1, C1.T],
            [B1.T @ S, -gamma * np.eye(m1), D11.T],
            [C1, D11, -gamma * np.eye(p1)],
        ]
    )
    L_R = W_R.T @ M_R @ W_R
    L_S = W_S.T @ M_S @ W_S
    coupling = cp.bmat([[R, np.eye(n)], [np.eye(n), S]])
    return [
        (L_R + L_R.T) / 2 << relax * np.eye(W_R.shape[1]),
        (L_S + L_S.T) / 2 << relax * np.eye(W_S.shape[1]),
        (coupling + coupling.T) / 2 >> -relax * np.eye(2 * n),
    ]


def _data_scale(part: PlantPartition) -> float:
    blocks = (part.A, part.B1, part.B2, part.C1, part.C2, part.D11)
    return max(max((np.linalg.norm(X, 2) for X in blocks if X.size), default=1.0), 1.0)


def _solve(problem: cp.Problem) -> str:
    try:
        with warnings.catch_warnings():  # "inaccurate" statuses are handled by the caller
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError:
        return "solver_error"
    return problem.status


def lmi_optimum(part: PlantPartition) -> float:
    """Minimum γ of the non-strict projected LMIs (at most the optimal H∞ level)."""
    n = part.A.shape[0]
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((n, n), symmetric=True)
    gamma = cp.Variable(nonneg=True)
    problem = cp.Problem(cp.Minimize(gamma), _projected_lmis(part, R, S, gamma, 0.0))
    status = _solve(problem)
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or gamma.value is None:
        raise SolverError(
            f"the projected H∞ LMI (γ minimization) ended with Clarabel status '{status}'; "
            "rescale the plant (balance its states, scale w and z) and retry"
        )
    return float(gamma.value)


def prove_lower_bound(part: PlantPartition, start: float, max_solves: int = 8) -> LowerBound:
    """The largest level ``start·(1 − step)`` proved infeasible, over a few steps.

    One cvxpy problem with γ as a parameter serves every level (compiled once).
    """
    n = part.A.shape[0]
    R = cp.Variable((n, n), symmetric=True)
    S = cp.Variable((n, n), symmetric=True)
    gamma = cp.Parameter(nonneg=True)
    relax = _RELAX * _data_scale(part)
    problem = cp.Problem(cp.Minimize(0), _projected_lmis(part, R, S, gamma, relax))
    solves = 0
    for step in _PROOF_STEPS[:max_solves]:
        level = start * (1.0 - step)
        if level <= 0:
            continue
        gamma.value = level
        solves += 1
        if _solve(problem) == cp.INFEASIBLE:
            return LowerBound(
                level,
                f"the projected H∞ LMIs at γ = {level:.8g}, relaxed by {_RELAX:.0e}·‖data‖, "
                "are certified infeasible by Clarabel (Farkas certificate)",
                solves,
            )
    return LowerBound(0.0, "no level could be proved infeasible", solves)
