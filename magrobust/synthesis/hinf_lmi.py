"""H∞ synthesis by linear matrix inequalities (cvxpy + Clarabel).

The bounded-real-lemma LMI after the linearizing change of controller variables of
Scherer, Gahinet & Chilali (1997, *IEEE TAC* 42(7), eq. for the H∞ channel; also Gahinet &
Apkarian 1994): with X, Y symmetric and (Â, B̂, Ĉ, D̂) free,

::

    ⎡ AY+YAᵀ+B2Ĉ+ĈᵀB2ᵀ        *                  *        *  ⎤
    ⎢ Â+(A+B2D̂C2)ᵀ      XA+AᵀX+B̂C2+C2ᵀB̂ᵀ         *        *  ⎥ ≺ 0,   ⎡Y  I⎤ ≻ 0,
    ⎢ (B1+B2D̂D21)ᵀ        (XB1+B̂D21)ᵀ           −γI       *  ⎥        ⎣I  X⎦
    ⎣ C1Y+D12Ĉ            C1+D12D̂C2          D11+D12D̂D21   −γI ⎦

is solved for the smallest γ. No rank condition on D12 or D21 is needed, so this method
also serves singular problems. The infimum of γ is then approached by ill-conditioned
controllers, so a second solve fixes γ at ``(1 + backoff)`` times the optimum and keeps
the variables bounded and ``[Y I; I X]`` away from singularity, which gives a controller
that can be reconstructed accurately. D22 ≠ 0 is handled by loop shifting.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import control
import cvxpy as cp
import numpy as np

from magrobust.errors import SolverError
from magrobust.lti.assumptions import PlantPartition
from magrobust.synthesis.hinf_lmi_bound import lmi_optimum
from magrobust.synthesis.hinf_result import VerifiedController, verify
from magrobust.synthesis.hinf_riccati import balanced

_STRICT = 1e-8  # margin that turns the strict LMIs into non-strict ones
_TIME_LIMIT_S = 3.0  # per SDP: the LMI controller is a bounded-time second opinion


def _sym(M):
    return (M + M.T) / 2


_DATA = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21")


@dataclass(frozen=True)
class _Template:
    """The LMI for one set of channel sizes, with the plant's data as cvxpy parameters.

    The products B2 D̂ C2, B2 D̂ D21, D12 D̂ C2 and D12 D̂ D21 have data on both sides of a
    variable, which cvxpy's parameter rules (DPP) forbid; they enter as Kronecker products
    acting on vec(D̂).  cvxpy then compiles each template once, and a new plant of the same
    sizes costs only the solve.
    """

    data: dict
    products: dict
    variables: tuple
    minimize: cp.Problem
    feasibility: cp.Problem
    level: cp.Parameter


def _product(kron, vec_Dh, rows, cols):
    return cp.reshape(kron @ vec_Dh, (rows, cols), order="F")


@functools.lru_cache(maxsize=16)
def _template(n: int, m1: int, m2: int, p1: int, p2: int) -> _Template:
    shapes = {
        "A": (n, n), "B1": (n, m1), "B2": (n, m2), "C1": (p1, n), "C2": (p2, n),
        "D11": (p1, m1), "D12": (p1, m2), "D21": (p2, m1),
    }  # fmt: skip
    data = {name: cp.Parameter(shape) for name, shape in shapes.items()}
    products = {
        "B2DhC2": cp.Parameter((n * n, m2 * p2)),
        "B2DhD21": cp.Parameter((n * m1, m2 * p2)),
        "D12DhC2": cp.Parameter((p1 * n, m2 * p2)),
        "D12DhD21": cp.Parameter((p1 * m1, m2 * p2)),
    }
    A, B1, B2, C1, C2 = (data[k] for k in ("A", "B1", "B2", "C1", "C2"))
    D11, D12, D21 = data["D11"], data["D12"], data["D21"]
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, n), symmetric=True)
    Ah = cp.Variable((n, n))
    Bh = cp.Variable((n, p2))
    Ch = cp.Variable((m2, n))
    Dh = cp.Variable((m2, p2))
    gamma = cp.Variable(nonneg=True)
    vec_Dh = cp.vec(Dh, order="F")
    M11 = A @ Y + B2 @ Ch
    M22 = X @ A + Bh @ C2
    M21 = Ah + (A + _product(products["B2DhC2"], vec_Dh, n, n)).T
    M31 = (B1 + _product(products["B2DhD21"], vec_Dh, n, m1)).T
    M32 = (X @ B1 + Bh @ D21).T
    M41 = C1 @ Y + D12 @ Ch
    M42 = C1 + _product(products["D12DhC2"], vec_Dh, p1, n)
    M43 = D11 + _product(products["D12DhD21"], vec_Dh, p1, m1)
    lmi = cp.bmat(
        [
            [M11 + M11.T, M21.T, M31.T, M41.T],
            [M21, M22 + M22.T, M32.T, M42.T],
            [M31, M32, -gamma * np.eye(m1), M43.T],
            [M41, M42, M43, -gamma * np.eye(p1)],
        ]
    )
    coupling = cp.bmat([[Y, np.eye(n)], [np.eye(n), X]])
    size = 2 * n + m1 + p1
    constraints = [
        _sym(lmi) << -_STRICT * np.eye(size),
        _sym(coupling) >> _STRICT * np.eye(2 * n),
    ]
    level = cp.Parameter(nonneg=True)
    return _Template(
        data,
        products,
        (X, Y, Ah, Bh, Ch, Dh, gamma),
        cp.Problem(cp.Minimize(gamma), constraints),
        cp.Problem(cp.Minimize(0), [*constraints, gamma <= level]),
        level,
    )


def _problem(part: PlantPartition) -> _Template:
    """The cached template for the plant's sizes, loaded with its data."""
    n, m1, m2 = part.A.shape[0], part.B1.shape[1], part.B2.shape[1]
    p1, p2 = part.C1.shape[0], part.C2.shape[0]
    template = _template(n, m1, m2, p1, p2)
    for name in _DATA:
        template.data[name].value = getattr(part, name)
    kron = {
        "B2DhC2": (part.C2.T, part.B2),
        "B2DhD21": (part.D21.T, part.B2),
        "D12DhC2": (part.C2.T, part.D12),
        "D12DhD21": (part.D21.T, part.D12),
    }
    for name, (left, right) in kron.items():
        template.products[name].value = np.kron(left, right)
    return template


def _solve(problem: cp.Problem, stage: str) -> None:
    try:
        with warnings.catch_warnings():  # "inaccurate" solutions are verified afterwards
            warnings.simplefilter("ignore", UserWarning)
            problem.solve(solver=cp.CLARABEL, time_limit=_TIME_LIMIT_S)
    except cp.error.SolverError as exc:
        raise SolverError(f"the H∞ LMI ({stage}) could not be solved by Clarabel: {exc}") from exc
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError(f"the H∞ LMI ({stage}) ended with solver status '{problem.status}'")


def _reconstruct(part: PlantPartition, X, Y, Ah, Bh, Ch, Dh):
    """Controller (Ak, Bk, Ck, Dk) from the LMI variables, with N Mᵀ = I − XY.

    The factors split the singular values of I − XY evenly (N = U Σ^½, M = V Σ^½), which
    keeps the controller's realization as well conditioned as I − XY allows; M = I puts
    all of its ill-conditioning into N⁻¹ (closed loops with condition numbers 1e13).
    """
    n = X.shape[0]
    # From P P⁻¹ = I with P = [X N; Nᵀ •], P⁻¹ = [Y M; Mᵀ •].
    U, sigma, Vt = np.linalg.svd(np.eye(n) - X @ Y)
    N = U * np.sqrt(sigma)
    M = Vt.T * np.sqrt(sigma)
    A, B2, C2 = part.A, part.B2, part.C2
    Dk = Dh
    Bk = np.linalg.solve(N, Bh - X @ B2 @ Dk)
    Ck = np.linalg.solve(M, (Ch - Dk @ C2 @ Y).T).T
    inner = Ah - N @ Bk @ C2 @ Y - X @ B2 @ Ck @ M.T - X @ (A + B2 @ Dk @ C2) @ Y
    Ak = np.linalg.solve(N, np.linalg.solve(M, inner.T).T)
    return Ak, Bk, Ck, Dk


@dataclass(frozen=True)
class LmiOutcome:
    """The verified LMI controller, the LMI's optimal γ (solver output) and the SDPs solved."""

    best: VerifiedController
    optimum: float
    count: int


def _controller_at_level(P, part, template, level, nmeas, ncon):
    """Solve the LMI feasibility problem at γ = level; a verified controller or None."""
    X, Y, Ah, Bh, Ch, Dh, _ = template.variables
    template.level.value = level
    try:
        _solve(template.feasibility, "feasibility")
    except SolverError:
        return None
    with np.errstate(all="ignore"):
        try:
            Ak, Bk, Ck, Dk = _reconstruct(
                part, X.value, Y.value, Ah.value, Bh.value, Ch.value, Dh.value
            )
        except np.linalg.LinAlgError:
            return None
    if not all(np.all(np.isfinite(M)) for M in (Ak, Bk, Ck, Dk)):
        return None
    K0 = control.ss(Ak, Bk, Ck, Dk)
    # Loop shifting: the LMI was solved for D22 = 0; K = K0 (I + D22 K0)⁻¹ for the true D22.
    D22 = part.D22
    K = K0.feedback(control.ss([], [], [], D22), sign=-1) if np.any(D22) else K0
    candidate = verify(P, K, nmeas, ncon, level)
    if candidate is None or not candidate.gamma <= level * (1 + 1e-6):
        return None
    return candidate


def lmi_synthesis(P, nmeas: int, ncon: int, *, backoff: float) -> LmiOutcome:
    """LMI H∞ synthesis; see :func:`magrobust.hinfsyn` (``method="lmi"``)."""
    Pb = balanced(P)
    part = PlantPartition.from_statespace(Pb, nmeas, ncon)
    template = _problem(part)
    gamma = template.variables[-1]
    try:
        _solve(template.minimize, "γ minimization")
        gamma_opt = float(gamma.value)
    except SolverError:  # the projected LMIs (R, S only) are smaller and often better posed
        gamma_opt = lmi_optimum(part)
    # Near γ_opt the feasible set is thin and I − XY nearly singular; a plain feasibility
    # solve a little above it lands near the analytic centre, which reconstructs well.
    # Badly scaled problems may need more room: the level is raised until it works.
    factor = max(backoff, 1e-3)
    count = 1
    for _ in range(8):
        level = gamma_opt * (1.0 + factor)
        candidate = _controller_at_level(P, part, template, level, nmeas, ncon)
        count += 1
        if candidate is not None:
            return LmiOutcome(candidate, gamma_opt, count)
        factor *= 2.0
    raise SolverError(
        f"the H∞ LMI gave γ_opt ≈ {gamma_opt:.6g} but no controller could be reconstructed "
        f"up to γ = {level:.6g} (ill-conditioned SDP); rescale the plant or use "
        "method='regularized'"
    )
