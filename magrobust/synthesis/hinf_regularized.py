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
decreases towards the singular problem's optimum; ε is decreased by decades (relative to the
plant's data) while that improves the verified γ of the true loop by more than 0.1 %.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from magrobust.errors import InfeasibleError, SolverError
from magrobust.lti.assumptions import PlantPartition
from magrobust.synthesis.hinf_riccati import Candidate, riccati_synthesis

_EPSILONS = tuple(10.0**-k for k in range(1, 9))
_IMPROVEMENT = 1e-3


@dataclass(frozen=True)
class RegularizedOutcome:
    """Best verified controller over the ε sweep, the ε that gave it and the SB10FD calls."""

    best: Candidate
    epsilon: float
    count: int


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


def regularized_synthesis(P, nmeas, ncon, rel_tol, backoff) -> RegularizedOutcome:
    """Riccati synthesis on P_ε for decreasing ε; the best loop verified on the true P."""
    part = PlantPartition.from_statespace(P, nmeas, ncon)
    scale = _data_scale(part)
    best, best_eps, count, gamma_range = None, None, 0, None
    errors = []
    for eps in _EPSILONS:
        Pe = regularized_plant(part, eps * scale)
        try:
            outcome = riccati_synthesis(Pe, nmeas, ncon, gamma_range, rel_tol, backoff, P)
        except (InfeasibleError, SolverError) as exc:
            errors.append(str(exc))
            if best is None:
                continue
            break
        count += outcome.count
        improved = best is None or outcome.best.gamma < best.gamma * (1.0 - _IMPROVEMENT)
        if best is None or outcome.best.gamma < best.gamma:
            best, best_eps = outcome.best, eps * scale
        if not improved:
            break
        # A smaller ε only lowers the regularized optimum: the current level stays feasible.
        gamma_range = (0.0, best.gamma_synthesis * (1.0 + 1e-6))
    if best is None:
        raise SolverError(
            "the ε-regularized Riccati synthesis found no stabilizing controller for any ε in "
            f"[{_EPSILONS[-1]:.0e}, {_EPSILONS[0]:.0e}]·‖data‖ ({errors[-1] if errors else ''});"
            " rescale the plant or use method='lmi'"
        )
    return RegularizedOutcome(best, float(best_eps), count)
