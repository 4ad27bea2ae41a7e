"""The result of H∞ synthesis and the verification every returned controller goes through.

Kept apart from the synthesis methods (``hinf``, ``hinf_lmi``, ``hinf_regularized``) so
that each imports it without importing the others.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from magrobust.lti.assumptions import HinfAssumptions
from magrobust.lti.norms import HinfNorm, hinfnorm, is_stable


@dataclass(frozen=True)
class HinfResult:
    """Result of :func:`magrobust.hinfsyn`.

    Attributes
    ----------
    K : control.StateSpace
        The controller, u = K y.
    gamma : float
        H∞ norm of ``closed_loop``, recomputed by :func:`magrobust.hinfnorm` (the γ the
        controller achieves).
    closed_loop : control.StateSpace
        ``P.lft(K, nu=ncon, ny=nmeas)``, from the exogenous inputs w to the outputs z.
    peak_frequency_rad_s : float
        Where the closed-loop gain peaks.
    gamma_synthesis : float
        The γ level at which the controller was computed (≥ ``gamma`` for the LMI method and,
        up to rounding of modes the controller cancels, for the Riccati method, see
        :func:`magrobust.synthesis.hinf_riccati.bisect`; for the regularized plant, the level
        on that plant).
    gamma_bounds : tuple of float
        ``(lower, upper)``: ``lower`` is a *proved* lower bound on the optimal γ (no
        stabilizing controller achieves ‖lft(P, K)‖∞ < lower; 0 when nothing was proved,
        see ``lower_bound_proof``), ``upper`` a γ that a verified controller achieves.
    method : str
        ``"riccati"``, ``"lmi"`` or ``"regularized riccati"``.
    iterations : int
        Number of γ levels tested (Riccati solves or SDPs).
    assumptions : HinfAssumptions
        The preconditions checked before synthesis.
    cross_check_gamma : float or None
        The γ of the other method, when ``cross_check=True``.
    lower_bound_proof : str
        How ``gamma_bounds[0]`` was proved.
    lmi_optimum : float or None
        Optimal value of the LMI (Gahinet–Apkarian) problem as the SDP solver returned it,
        when it was solved: an optimizer output, accurate to the solver's tolerance.
    note : str
        When ``gamma`` is more than 1 % above ``lmi_optimum`` or above ``gamma_bounds[0]``
        (or no lower bound was proved, or the LMI optimum was not computed): how far, and
        why; else ``""``.
    lmi_optimum_gap : float or None
        ``gamma / lmi_optimum − 1`` when the LMI optimum was computed (negative when the
        solver's optimum lies above an achieved γ, i.e. it is inaccurate), else None.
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
    lower_bound_proof: str = ""
    lmi_optimum: float | None = None
    note: str = ""
    lmi_optimum_gap: float | None = None

    @property
    def optimality_gap(self) -> float:
        """Relative distance ``gamma / gamma_bounds[0] − 1`` (``inf`` without a lower bound)."""
        lower = self.gamma_bounds[0]
        return self.gamma / lower - 1.0 if lower > 0 else float("inf")


@dataclass(frozen=True)
class VerifiedController:
    """A controller whose closed loop with the true plant is stable, with its norm."""

    K: control.StateSpace
    closed_loop: control.StateSpace
    norm: HinfNorm
    gamma_synthesis: float

    @property
    def gamma(self) -> float:
        return self.norm.value


def verify(P, K, nmeas: int, ncon: int, gamma_synthesis: float) -> VerifiedController | None:
    """Close the loop ``P.lft(K)``; return it with its H∞ norm when stable, else None."""
    try:
        closed_loop = P.lft(K, nu=ncon, ny=nmeas)
    except ValueError:  # I − D22 Dk singular: the loop is not well posed
        return None
    if not np.all(np.isfinite(closed_loop.A)) or not is_stable(closed_loop):
        return None
    norm = hinfnorm(closed_loop)
    if not np.isfinite(norm.value):
        return None
    return VerifiedController(K, closed_loop, norm, float(gamma_synthesis))
