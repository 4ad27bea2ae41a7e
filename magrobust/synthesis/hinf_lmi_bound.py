"""The optimal H∞ level by the projected (elimination) LMIs, and a proof of a lower bound.

Gahinet & Apkarian (1994, *Int. J. Robust Nonlinear Control* 4, Thm 4.3): a stabilizing
controller with ‖lft(P, K)‖∞ < γ exists if and only if there are symmetric R, S with

::

    W_Rᵀ ⎡AR+RAᵀ  RC1ᵀ  B1 ⎤ W_R ≺ 0,   W_Sᵀ ⎡AᵀS+SA  SB1  C1ᵀ⎤ W_S ≺ 0,   ⎡R  I⎤ ⪰ 0,
         ⎢C1R     −γI   D11⎥                 ⎢B1ᵀS    −γI  D11ᵀ⎥              ⎣I  S⎦
         ⎣B1ᵀ     D11ᵀ  −γI⎦                 ⎣C1      D11  −γI ⎦

W_R = diag(N_R, I), W_S = diag(N_S, I), the columns of N_R and N_S bases of the null spaces of
[B2ᵀ D12ᵀ] and [C2 D21].  No rank condition on D12 or D21 is needed, D22 plays no role (it
is removed by loop shifting), and the only unknowns are R and S: n(n+1) scalars.

Two uses.  ``lmi_optimum`` minimizes γ over the non-strict version of these LMIs, which
relaxes the strict ones, so its optimum is at most the optimal γ (an optimizer output, to
the solver's tolerance).  ``prove_lower_bound`` proves a level γ₀ infeasible: the same
LMIs at γ = γ₀, relaxed further by a margin (each ≺ 0 replaced by ⪯ η·I), are declared
infeasible by Clarabel, and its Farkas certificate is re-checked here: dual matrices
Z_i ⪰ 0 with Σ⟨Z_i, M_i(R, S)⟩ independent of R, S and negative, where M_i ⪰ 0 are the
relaxed LMIs, which no (R, S) can then satisfy.  The certificate is made exactly orthogonal
to the variables' directions by a least-squares correction, and accepted when each Z_i is
positive semidefinite to 1e-9 of its norm and the constant is below −1e-10 of ‖b‖·‖z‖
(its rounding is ~1e-16 of that; a floating-point check, not exact arithmetic).  Then no
controller achieves ‖lft(P, K)‖∞ < γ₀.  Levels below the optimum are tried until one is proved.

The SDPs are given to Clarabel directly (cones in its upper-triangle, √2-scaled
vectorization): the cvxpy compilation cost seconds per problem on small plants, and the
certificate is needed.  Clarabel forms dense blocks for each cone, so the cost grows like
n⁶: about 0.1 s at 10 states, seconds at 25, minutes at 60; ``time_limit_s`` bounds it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import clarabel
import numpy as np
import scipy.linalg
import scipy.sparse

from magrobust.errors import SolverError
from magrobust.lti.assumptions import PlantPartition

_RELAX = 1e-9  # margin η, relative to the scale of the LMI data
_PROOF_STEPS = (1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 0.6)  # γ₀ = start · (1 − step)
_PSD_TOL = 1e-9
_REFINE_SOLVES = 2
_GAP_TOL = 1e-10  # relative to ‖b‖·‖z‖: far above the rounding of bᵀz


@dataclass(frozen=True)
class LowerBound:
    """A proved lower bound on the optimal γ and how it was proved."""

    value: float
    proof: str
    solves: int


def _null_basis(M: np.ndarray) -> np.ndarray:
    return scipy.linalg.null_space(M, rcond=1e-10)


def _svec_indices(d: int):
    """Rows i ≤ j of a d×d symmetric matrix in Clarabel's order, with the √2 weights."""
    j, i = np.tril_indices(d)
    return i, j, np.where(i == j, 1.0, np.sqrt(2.0))


def svec(M: np.ndarray) -> np.ndarray:
    i, j, w = _svec_indices(M.shape[0])
    return w * M[i, j]


def smat(v: np.ndarray, d: int) -> np.ndarray:
    i, j, w = _svec_indices(d)
    M = np.zeros((d, d))
    M[i, j] = v / w
    M[j, i] = v / w
    return M


def _congruence_columns(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Columns svec(P E_k Qᵀ + Q E_k Pᵀ) over the svec basis E_k of n×n symmetric matrices."""
    d, n = P.shape
    a, b, w_out = _svec_indices(d)
    i, j, _ = _svec_indices(n)
    w_in = np.where(i == j, 0.5, 1.0 / np.sqrt(2.0))
    out = np.empty((a.size, i.size))
    for start in range(0, a.size, 512):
        rows = slice(start, start + 512)
        Pa, Pb, Qa, Qb = P[a[rows]], P[b[rows]], Q[a[rows]], Q[b[rows]]
        value = (
            Pa[:, i] * Qb[:, j] + Pa[:, j] * Qb[:, i] + Qa[:, i] * Pb[:, j] + Qa[:, j] * Pb[:, i]
        )
        out[rows] = value * w_out[rows, None] * w_in[None, :]
    return out


@dataclass(frozen=True)
class _Cones:
    """s = b − A x in PSD cones of the sizes ``dims``; x = [svec R, svec S, (γ)]."""

    A: np.ndarray
    b: np.ndarray
    dims: tuple[int, ...]


def _projected_cones(part: PlantPartition, gamma: float | None, relax: float) -> _Cones:
    """The relaxed LMIs as ηI − L_R ⪰ 0, ηI − L_S ⪰ 0, [R I; I S] + ηI ⪰ 0.

    ``gamma`` None makes γ the last variable; else it is fixed.
    """
    A, B1, B2, C1, C2 = part.A, part.B1, part.B2, part.C1, part.C2
    D11, D12, D21 = part.D11, part.D12, part.D21
    n, m1, p1 = A.shape[0], B1.shape[1], C1.shape[0]
    nt = n * (n + 1) // 2
    N_R = _null_basis(np.hstack([B2.T, D12.T]))
    N_S = _null_basis(np.hstack([C2, D21]))
    W_R = scipy.linalg.block_diag(N_R, np.eye(m1))
    W_S = scipy.linalg.block_diag(N_S, np.eye(p1))
    blocks = []  # per LMI: its size, and svec(M) = const + lin·(R or S) + γ·gam
    for W, G, k, corner, D in (
        (W_R, np.vstack([A, C1, np.zeros((m1, n))]), p1, B1, D11),
        (W_S, np.vstack([A.T, B1.T, np.zeros((p1, n))]), m1, C1.T, D11.T),
    ):
        size = G.shape[0]
        F = np.zeros((size, size))  # the LMI's constant part, [0 0 corner; 0 0 D; • • 0]
        F[:n, n + k :] = corner
        F[n : n + k, n + k :] = D
        F = F + F.T
        U = np.eye(size)[:, :n]
        d = W.shape[1]
        lin = -_congruence_columns(W.T @ G, W.T @ U)  # M = ηI − L: minus the R (S) part
        const = relax * np.eye(d) - W.T @ F @ W
        gam = W.T @ np.diag(np.r_[np.zeros(n), np.ones(size - n)]) @ W  # −γI blocks of L
        blocks.append((d, lin, svec(const), svec(gam)))
    (dR, linR, cR, gR), (dS, linS, cS, gS) = blocks
    J = np.eye(2 * n)
    linC_R = _congruence_columns(J[:, :n], J[:, :n] / 2)
    linC_S = _congruence_columns(J[:, n:], J[:, n:] / 2)
    couple = np.block([[np.zeros((n, n)), np.eye(n)], [np.eye(n), np.zeros((n, n))]])
    cC = svec(couple + relax * J)
    nvar = 2 * nt + (1 if gamma is None else 0)
    rows = [np.zeros((c.size, nvar)) for c in (cR, cS, cC)]
    rows[0][:, :nt] = linR
    rows[1][:, nt : 2 * nt] = linS
    rows[2][:, :nt] = linC_R
    rows[2][:, nt : 2 * nt] = linC_S
    consts = [cR, cS, cC]
    if gamma is None:
        rows[0][:, -1], rows[1][:, -1] = gR, gS
    else:
        consts[0], consts[1] = cR + gamma * gR, cS + gamma * gS
    M = np.vstack(rows)  # svec(M(x)) = const + M x; Clarabel: s = b − A x
    return _Cones(-M, np.concatenate(consts), (dR, dS, 2 * n))


def _data_scale(part: PlantPartition) -> float:
    blocks = (part.A, part.B1, part.B2, part.C1, part.C2, part.D11)
    return max(max((np.linalg.norm(X, 2) for X in blocks if X.size), default=1.0), 1.0)


def _clarabel(cones: _Cones, q: np.ndarray, time_limit_s: float | None):
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.max_iter = 300
    if time_limit_s is not None:
        settings.time_limit = float(time_limit_s)
    A = scipy.sparse.csc_matrix(cones.A)
    A.eliminate_zeros()
    nvar = cones.A.shape[1]
    solver = clarabel.DefaultSolver(
        scipy.sparse.csc_matrix((nvar, nvar)),
        q,
        A,
        cones.b,
        [clarabel.PSDTriangleConeT(d) for d in cones.dims],
        settings,
    )
    return solver.solve()


def corrected_certificate(cones: _Cones, z: np.ndarray) -> np.ndarray | None:
    """The Farkas certificate z of {x : b − A x ∈ K}, re-checked, or None.

    The least-squares correction removes Aᵀz (the part of Σ⟨Z_i, M_i⟩ that would depend on
    x); then each Z_i must be PSD to ``_PSD_TOL`` of its norm and bᵀz < −``_GAP_TOL``·‖b‖‖z‖.
    """
    z = np.asarray(z, dtype=float)
    if not np.all(np.isfinite(z)):
        return None
    A = cones.A
    correction, *_ = np.linalg.lstsq(A.T, A.T @ z, rcond=None)
    z = z - correction
    scale = np.linalg.norm(z)
    if scale == 0 or not np.linalg.norm(A.T @ z) <= 1e-9 * scale * max(np.linalg.norm(A), 1):
        return None
    offset = 0
    for d in cones.dims:
        size = d * (d + 1) // 2
        Z = smat(z[offset : offset + size], d)
        offset += size
        if np.linalg.eigvalsh(Z)[0] < -_PSD_TOL * max(np.linalg.norm(Z, 2), 1e-300):
            return None
    if not cones.b @ z < -_GAP_TOL * np.linalg.norm(cones.b) * scale:
        return None
    return z


def lmi_optimum(part: PlantPartition, time_limit_s: float | None = None) -> float:
    """Minimum γ of the non-strict projected LMIs (at most the optimal H∞ level)."""
    cones = _projected_cones(part, None, 0.0)
    q = np.zeros(cones.A.shape[1])
    q[-1] = 1.0
    solution = _clarabel(cones, q, time_limit_s)
    status = str(solution.status)
    if status not in ("Solved", "AlmostSolved"):
        raise SolverError(
            f"the projected H∞ LMI (γ minimization) ended with Clarabel status '{status}'; "
            "rescale the plant (balance its states, scale w and z) and retry"
        )
    return float(solution.x[-1])


def infeasibility_certificate(part: PlantPartition, level: float, time_limit_s=None):
    """``(cones, z)``: the relaxed projected LMIs at γ = level and a re-checked Farkas
    certificate of their infeasibility (see the module docstring), or None."""
    cones = _projected_cones(part, level, _RELAX * _data_scale(part))
    solution = _clarabel(cones, np.zeros(cones.A.shape[1]), time_limit_s)
    if str(solution.status) not in ("PrimalInfeasible", "AlmostPrimalInfeasible"):
        return None
    z = corrected_certificate(cones, np.asarray(solution.z))
    return None if z is None else (cones, z)


def prove_level(part: PlantPartition, level: float, time_limit_s: float | None = None) -> bool:
    """Whether the relaxed projected LMIs at γ = level are proved infeasible (re-checked)."""
    return infeasibility_certificate(part, level, time_limit_s) is not None


def prove_lower_bound(
    part: PlantPartition,
    start: float,
    max_solves: int = 8,
    time_limit_s: float | None = None,
    budget_s: float | None = None,
) -> LowerBound:
    """The largest level ``start·(1 − step)`` proved infeasible, over a few steps, then
    refined by two bisection steps towards the last level not proved.

    ``time_limit_s`` bounds each solve (wall time) and ``budget_s`` the whole search (CPU
    time; no new level is tried after it): what is proved is proved, only how tight may
    depend on the machine.
    """
    began = time.process_time()  # CPU time: the same budget on a loaded machine
    solves, proved, unproved = 0, None, start
    for step in _PROOF_STEPS[:max_solves]:
        level = start * (1.0 - step)
        if level <= 0:
            continue
        if budget_s is not None and time.process_time() - began > budget_s:
            break
        solves += 1
        if prove_level(part, level, time_limit_s):
            proved = float(level)
            break
        unproved = level
    if proved is None:
        return LowerBound(0.0, "no level could be proved infeasible", solves)
    for _ in range(_REFINE_SOLVES if proved < unproved * (1.0 - 1e-3) else 0):
        if budget_s is not None and time.process_time() - began > budget_s:
            break
        level = np.sqrt(proved * unproved)
        solves += 1
        if prove_level(part, level, time_limit_s):
            proved = float(level)
        else:
            unproved = level
    return LowerBound(
        proved,
        f"the projected H∞ LMIs at γ = {proved:.8g}, relaxed by {_RELAX:.0e}·‖data‖, are "
        "certified infeasible by Clarabel's Farkas certificate, re-checked (PSD dual "
        "matrices, a negative constant term)",
        solves,
    )
