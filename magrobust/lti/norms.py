"""System norms: the H∞ norm of continuous- and discrete-time systems.

The computation is SLICOT's AB13DD (Bruinsma–Steinbuch / Boyd–Balakrishnan two-step
Hamiltonian method) through slycot, at a relative tolerance of 1e-10, on the real Schur form
of the system, cross-checked by frequency-response evaluations and a Hamiltonian test (see
:func:`hinfnorm`), so the returned value is accurate to far better than 1e-6 relative.
"""

from __future__ import annotations

from typing import NamedTuple

import control
import numpy as np
import scipy.linalg
import slycot

from magrobust.errors import InvalidInputError, SolverError

_AB13DD_TOL = 1e-10
_CHECK_RTOL = 1e-9  # a gain this much above AB13DD's value means AB13DD missed the peak
_HAMILTONIAN_ROUNDS = 20


class HinfNorm(NamedTuple):
    """H∞ norm and the frequency of its peak; unpacks as ``(value, peak_frequency_rad_s)``.

    Attributes
    ----------
    value : float
        sup over frequency of the largest singular value; ``inf`` for an unstable system.
    peak_frequency_rad_s : float
        Frequency of the peak in rad/s (for a discrete system: rad/s of the sampled signal,
        i.e. the angle of z divided by Ts); ``nan`` for an unstable system.
    """

    value: float
    peak_frequency_rad_s: float


def as_statespace(sys, *, what: str = "system") -> control.StateSpace:
    """Convert a python-control LTI system to ``StateSpace``, rejecting anything else."""
    if isinstance(sys, control.StateSpace):
        return sys
    if isinstance(sys, control.TransferFunction):
        return control.ss(sys)
    raise InvalidInputError(
        f"{what} must be a python-control StateSpace or TransferFunction, got {type(sys).__name__}"
    )


def is_stable(sys, *, margin: float = 0.0) -> bool:
    """Whether every pole lies strictly inside the stability region.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
    margin : float
        Required distance: Re(p) < -margin (continuous) or |p| < 1 - margin (discrete).
    """
    sys = as_statespace(sys)
    if sys.nstates == 0:
        return True
    poles = np.linalg.eigvals(np.asarray(sys.A, dtype=float))
    if sys.isdtime():
        return bool(np.all(np.abs(poles) < 1.0 - margin))
    return bool(np.all(poles.real < -margin))


def hinfnorm(sys) -> HinfNorm:
    """H∞ norm of a stable LTI system and the frequency where it peaks (MATLAB ``hinfnorm``).

    AB13DD runs on the real Schur form of the system (an orthogonal change of coordinates,
    which keeps rounding at the level of ‖A‖): on closed loops with near pole–zero
    cancellations, as LMI controllers produce, AB13DD on the original coordinates has been
    seen to miss the peak by 1–2 %.  Its answer is then cross-checked: σ̄ is evaluated at
    the peak it reports, at the poles' frequencies and on a logarithmic grid, and (continuous
    time) the Hamiltonian of the bounded-real lemma at the found level must have no
    imaginary-axis eigenvalue.  Any frequency where σ̄ exceeds AB13DD's value raises the
    answer to that σ̄ (a value the system attains), and the Hamiltonian search continues
    from there (Boyd–Balakrishnan), so the returned value is never below a gain the system
    is seen to attain.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous- or discrete-time system.

    Returns
    -------
    HinfNorm
        ``(value, peak_frequency_rad_s)``; ``(inf, nan)`` when the system is unstable or
        has poles on the stability boundary (as MATLAB returns ``Inf``).
    """
    sys = as_statespace(sys)
    D = np.atleast_2d(np.asarray(sys.D, dtype=float))
    if not np.all(np.isfinite(D)) or not all(
        np.all(np.isfinite(np.asarray(X, dtype=float))) for X in (sys.A, sys.B, sys.C)
    ):
        raise InvalidInputError("hinfnorm: the system has non-finite entries")
    n, m, p = sys.nstates, sys.ninputs, sys.noutputs
    if m == 0 or p == 0:
        return HinfNorm(0.0, 0.0)
    if n == 0:
        return HinfNorm(float(np.linalg.norm(D, 2)), 0.0)
    if not is_stable(sys):
        return HinfNorm(float("inf"), float("nan"))
    A, Z = scipy.linalg.schur(np.asarray(sys.A, dtype=float), output="real")
    B = Z.T @ np.asarray(sys.B, dtype=float).reshape(n, m)
    C = np.asarray(sys.C, dtype=float).reshape(p, n) @ Z
    D = D.reshape(p, m)
    Ts = None
    if sys.isdtime():
        Ts = float(sys.dt) if sys.dt not in (True, None) else 1.0
    dico = "C" if Ts is None else "D"
    jobd = "D" if np.any(D != 0) else "Z"
    try:
        gpeak, fpeak = slycot.ab13dd(
            dico, "I", "S", jobd, n, m, p, A, np.eye(n), B, C, D, tol=_AB13DD_TOL
        )
    except slycot.exceptions.SlycotError as exc:
        raise SolverError(f"hinfnorm: SLICOT AB13DD failed ({exc})") from exc
    value, peak = _cross_checked(A, B, C, D, Ts, float(gpeak), float(fpeak))
    if Ts is not None:
        peak = peak / Ts
    return HinfNorm(value, peak)


def _gains(A, B, C, D, Ts, omega: np.ndarray) -> np.ndarray:
    """σ̄ of the frequency response at each ω (rad/s; for a discrete system ωTs in rad)."""
    omega = np.asarray(omega, dtype=float)
    gains = np.full(omega.shape, float(np.linalg.norm(D, 2)))
    finite = np.isfinite(omega)
    if np.any(finite):
        s = 1j * omega[finite] if Ts is None else np.exp(1j * omega[finite])
        n = A.shape[0]
        pencils = s[:, None, None] * np.eye(n) - A
        G = D + C @ np.linalg.solve(pencils, np.broadcast_to(B, (s.size, *B.shape)))
        gains[finite] = np.linalg.svd(G, compute_uv=False)[:, 0]
    return gains


def _cross_checked(A, B, C, D, Ts, value, peak):
    """Raise AB13DD's (value, peak) to any larger gain found by a grid and the Hamiltonian."""
    best, best_w = (value, peak) if np.isfinite(peak) else (value, np.inf)
    poles = np.linalg.eigvals(A)
    if Ts is None:
        magnitudes = np.abs(poles)
        low = max(np.min(magnitudes), 1e-8) / 100.0
        high = max(np.max(magnitudes), low) * 100.0
        grid = np.concatenate([[0.0], np.abs(poles.imag), magnitudes, np.geomspace(low, high, 120)])
    else:
        grid = np.concatenate([[0.0, np.pi], np.abs(np.angle(poles)), np.linspace(0, np.pi, 120)])
    grid = np.unique(np.concatenate([[best_w], grid]))
    gains = _gains(A, B, C, D, Ts, grid)
    k = int(np.argmax(gains))
    if gains[k] > best:
        best, best_w = float(gains[k]), float(grid[k])
    if Ts is None:
        for _ in range(_HAMILTONIAN_ROUNDS):
            crossings = _axis_crossings(A, B, C, D, best * (1.0 + _CHECK_RTOL))
            if crossings.size == 0:
                break
            points = np.concatenate([crossings, (crossings[1:] + crossings[:-1]) / 2])
            gains = _gains(A, B, C, D, Ts, points)
            k = int(np.argmax(gains))
            if gains[k] <= best * (1.0 + _CHECK_RTOL):
                break
            best, best_w = float(gains[k]), float(points[k])
    return best, best_w


def _axis_crossings(A, B, C, D, gamma) -> np.ndarray:
    """Frequencies ω ≥ 0 where γ is a singular value of G(jω) (Hamiltonian eigenvalues jω)."""
    m, p = B.shape[1], C.shape[0]
    if np.linalg.norm(D, 2) >= gamma:
        return np.array([])
    R = D.T @ D - gamma**2 * np.eye(m)
    S = D @ D.T - gamma**2 * np.eye(p)
    Ri_Bt = np.linalg.solve(R, B.T)
    H = np.block(
        [
            [A - B @ np.linalg.solve(R, D.T @ C), -gamma * B @ Ri_Bt],
            [gamma * C.T @ np.linalg.solve(S, C), -A.T + C.T @ D @ Ri_Bt],
        ]
    )
    eig = np.linalg.eigvals(H)
    scale = max(np.max(np.abs(eig)), 1.0)
    on_axis = np.abs(eig.real) <= 1e-8 * scale
    return np.unique(np.abs(eig[on_axis].imag))
