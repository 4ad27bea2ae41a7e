"""Continuous-to-discrete conversion of LTI systems (``c2d``) and back (``d2c``).

MATLAB-familiar names for taking a controller K(s) to the flight computer's K(z).  Both take
and return python-control systems: a :class:`control.StateSpace` in gives a ``StateSpace``
out, a :class:`control.TransferFunction` in gives a ``TransferFunction`` out, and the input,
output and (where the realization is kept) state names survive.

Methods of :func:`c2d`
----------------------
``zoh``
    Zero-order hold, exact for piecewise-constant inputs: A_d = e^{A Ts}, B_d = ∫_0^Ts e^{Aτ} dτ B
    (one matrix exponential of [[A, B], [0, 0]] Ts, via :func:`scipy.signal.cont2discrete`).
    Step-invariant; poles map as z = e^{p Ts}.
``foh``
    First-order (triangle) hold, exact for piecewise-linear inputs; ramp-invariant.
``tustin``
    Bilinear transform s = (2/Ts)(z − 1)/(z + 1), or with ``prewarp_rad_s`` = ω₀
    s = (ω₀ / tan(ω₀ Ts / 2))(z − 1)/(z + 1), so that K_d(e^{jω₀Ts}) = K(jω₀) exactly.  The
    imaginary axis maps onto the unit circle: K_d(e^{jωTs}) = K(jω_c), ω_c = (2/Ts) tan(ωTs/2).
``matched``
    Pole-zero matching (SISO only): finite poles and zeros map as z = e^{s Ts}; of the r zeros
    at infinity (r = relative degree) r − 1 are mapped to z = −1 and one stays at infinity, so
    a strictly proper K(s) gives a strictly proper K(z) (one sample of computation time); the
    gain matches K at s = 0 (z = 1), or at a real point s₀ > 0 when K has a pole or zero at 0.
    A state-space input is first reduced to a minimal transfer function (so its state names
    cannot survive), and the result is realized again as state space.
``impulse``
    Impulse invariance with the convention h_d[k] = Ts · h(k Ts) for k ≥ 1 and
    h_d[0] = Ts · C B + D, where h(t) = C e^{At} B is the continuous impulse response without
    its D δ(t) part: A_d = e^{A Ts}, B_d = Ts A_d B, C_d = C, D_d = D + Ts C B.  (scipy's
    ``impulse`` refuses D ≠ 0, hence our own code.)

:func:`d2c` inverts ``zoh`` through a matrix logarithm of [[A_d, B_d], [0, I]] and ``tustin``
(with or without prewarping) in closed form.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import scipy.linalg as sla
import scipy.signal as sig

from magrobust.errors import InvalidInputError
from magrobust.lti.plant_checks import keeps_eigenvalues, unsafe_eigenvalues

__all__ = ["C2D_METHODS", "D2C_METHODS", "c2d", "d2c"]

C2D_METHODS = ("zoh", "foh", "tustin", "matched", "impulse")
D2C_METHODS = ("zoh", "tustin")


def _check_sampling_period(Ts) -> float:
    try:
        Ts = float(Ts)
    except (TypeError, ValueError):
        message = f"Ts must be a positive finite number of seconds, got {Ts!r}."
        raise InvalidInputError(message) from None
    if not math.isfinite(Ts) or Ts <= 0.0:
        raise InvalidInputError(f"Ts must be a positive finite number of seconds, got {Ts!r}.")
    return Ts


def _check_system(sys, what: str) -> None:
    if not isinstance(sys, (ct.StateSpace, ct.TransferFunction)):
        raise InvalidInputError(
            f"{what} must be a control.StateSpace or control.TransferFunction, "
            f"got {type(sys).__name__}."
        )
    if isinstance(sys, ct.TransferFunction):
        for i in range(sys.noutputs):
            for j in range(sys.ninputs):
                num = np.trim_zeros(np.atleast_1d(sys.num[i][j]), "f")
                den = np.trim_zeros(np.atleast_1d(sys.den[i][j]), "f")
                if num.size > den.size:
                    raise InvalidInputError(
                        f"{what} is not proper: entry ({i}, {j}) has a numerator of higher "
                        "degree than its denominator."
                    )


def _check_prewarp(prewarp_rad_s, Ts: float) -> float | None:
    if prewarp_rad_s is None:
        return None
    w0 = float(prewarp_rad_s)
    if not (math.isfinite(w0) and 0.0 < w0 < math.pi / Ts):
        raise InvalidInputError(
            f"prewarp_rad_s must lie in (0, pi/Ts) = (0, {math.pi / Ts:.6g}) rad/s, got {w0!r}."
        )
    return w0


def _tustin_half_step(Ts: float, w0: float | None) -> float:
    """h in s = (1/h)(z − 1)/(z + 1): Ts/2, or tan(ω₀Ts/2)/ω₀ with prewarping."""
    return Ts / 2.0 if w0 is None else math.tan(w0 * Ts / 2.0) / w0


def _as_statespace(sys) -> ct.StateSpace:
    return sys if isinstance(sys, ct.StateSpace) else ct.ss(sys)


def _rebuild(template, A, B, C, D, dt, *, keep_states: bool):
    """System of the template's type with its signal names, new matrices and time base."""
    kwargs = {"inputs": template.input_labels, "outputs": template.output_labels}
    if keep_states and isinstance(template, ct.StateSpace):
        kwargs["states"] = template.state_labels
    out = ct.ss(A, B, C, D, dt, **kwargs)
    if isinstance(template, ct.TransferFunction):
        return ct.tf(out)
    return out


def c2d(sys, Ts, method: str = "zoh", *, prewarp_rad_s=None):
    """Discretize a continuous-time LTI system.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        Continuous-time system (``dt == 0``), proper.
    Ts : float
        Sampling period in seconds, positive and finite.
    method : {"zoh", "foh", "tustin", "matched", "impulse"}
        Discretization method (see the module docstring for the formulas and conventions).
    prewarp_rad_s : float, optional
        Tustin only: frequency ω₀ in rad/s, 0 < ω₀ < π/Ts, at which the discrete frequency
        response equals the continuous one exactly.

    Returns
    -------
    control.StateSpace or control.TransferFunction
        Discrete-time system with ``dt == Ts``, of the same type as ``sys``, with the same
        input and output names (and state names for the state-space methods).

    Raises
    ------
    InvalidInputError
        Bad Ts, unknown method, a discrete-time or non-proper system, ``matched`` on a MIMO
        system, or a prewarp frequency outside (0, π/Ts).
    """
    Ts = _check_sampling_period(Ts)
    if method not in C2D_METHODS:
        raise InvalidInputError(f"Unknown c2d method {method!r}; choose one of {C2D_METHODS}.")
    _check_system(sys, "c2d's sys")
    if sys.isdtime(strict=True):
        raise InvalidInputError("c2d needs a continuous-time system, but sys is discrete-time.")
    if prewarp_rad_s is not None and method != "tustin":
        raise InvalidInputError(f"prewarp_rad_s applies to method 'tustin' only, not {method!r}.")
    w0 = _check_prewarp(prewarp_rad_s, Ts)

    if method == "matched":
        return _c2d_matched(sys, Ts)

    ss_sys = _as_statespace(sys)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (ss_sys.A, ss_sys.B, ss_sys.C, ss_sys.D))
    if method in ("zoh", "foh"):
        Ad, Bd, Cd, Dd, _ = sig.cont2discrete((A, B, C, D), Ts, method=method)
    elif method == "tustin":
        # Tustin with any prewarp is the bilinear map with an effective period 2h.
        h = _tustin_half_step(Ts, w0)
        Ad, Bd, Cd, Dd, _ = sig.cont2discrete((A, B, C, D), 2.0 * h, method="bilinear")
    else:  # impulse
        Ad = sla.expm(A * Ts)
        Bd = Ts * (Ad @ B)
        Cd = C
        Dd = D + Ts * (C @ B)
    return _rebuild(sys, Ad, Bd, Cd, Dd, Ts, keep_states=True)


def _refuse_unstable_hidden_modes(sys: ct.StateSpace) -> None:
    """Matched mapping works on the transfer function, which has no hidden modes.

    An unstable uncontrollable or unobservable mode of a controller stays in the closed loop,
    so dropping it would hide an instability: refuse instead.
    """
    unsafe = unsafe_eigenvalues(np.asarray(sys.A, dtype=float))
    if unsafe.size and not keeps_eigenvalues(unsafe, sys.minreal().A):
        modes = ", ".join(f"{complex(e):.6g}" for e in unsafe)
        raise InvalidInputError(
            "c2d method 'matched' maps the transfer function, which loses a mode of this "
            f"realization on or right of the imaginary axis (eigenvalues {modes}); use 'zoh' or "
            "'tustin', which keep every state."
        )


def _c2d_matched(sys, Ts: float):
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise InvalidInputError(
            f"c2d method 'matched' needs a SISO system, got {sys.noutputs} outputs and "
            f"{sys.ninputs} inputs."
        )
    if isinstance(sys, ct.StateSpace):
        _refuse_unstable_hidden_modes(sys)
    tf_sys = sys if isinstance(sys, ct.TransferFunction) else ct.tf(sys)
    tf_sys = tf_sys.minreal() if isinstance(sys, ct.StateSpace) else tf_sys
    zeros_s = np.atleast_1d(tf_sys.zeros())
    poles_s = np.atleast_1d(tf_sys.poles())
    relative_degree = poles_s.size - zeros_s.size
    zeros_z = np.concatenate([np.exp(zeros_s * Ts), -np.ones(max(relative_degree - 1, 0))])
    poles_z = np.exp(poles_s * Ts)

    # Match the gain at s = 0, or at the first real s0 > 0 clear of every pole and zero.
    roots = np.concatenate([zeros_s, poles_s])
    candidates = [0.0] + [0.1 * k / Ts for k in range(1, 20)]
    scale = max(1.0, float(np.max(np.abs(roots)))) if roots.size else 1.0
    s0 = next(c for c in candidates if roots.size == 0 or np.min(np.abs(roots - c)) > 1e-6 * scale)
    k_s = complex(tf_sys(s0)) if s0 != 0.0 else complex(tf_sys.dcgain())
    z0 = math.exp(s0 * Ts)
    unit = np.prod(z0 - zeros_z) / np.prod(z0 - poles_z)
    gain = (k_s / unit).real

    num = (
        gain * np.real_if_close(np.poly(zeros_z), tol=1e6).real
        if zeros_z.size
        else np.array([gain])
    )
    den = np.real_if_close(np.poly(poles_z), tol=1e6).real
    tf_d = ct.tf(num, den, Ts, inputs=sys.input_labels, outputs=sys.output_labels)
    if isinstance(sys, ct.TransferFunction):
        return tf_d
    return ct.ss(tf_d, inputs=sys.input_labels, outputs=sys.output_labels)


def d2c(sysd, method: str = "zoh", *, prewarp_rad_s=None):
    """Convert a discrete-time LTI system to continuous time (inverse of :func:`c2d`).

    Parameters
    ----------
    sysd : control.StateSpace or control.TransferFunction
        Discrete-time system with a numeric sampling period ``dt`` in seconds.
    method : {"zoh", "tustin"}
        ``zoh``: A and B from the principal matrix logarithm of [[A_d, B_d], [0, I]] / Ts
        (needs no pole of A_d at 0 or on the negative real axis); ``tustin``: the inverse
        bilinear map (needs no pole at z = −1).
    prewarp_rad_s : float, optional
        Tustin only: the prewarp frequency in rad/s used by the forward :func:`c2d`.

    Returns
    -------
    control.StateSpace or control.TransferFunction
        Continuous-time system of the same type, with the same signal names.

    Raises
    ------
    InvalidInputError
        A continuous system, an unknown method, a prewarp frequency outside (0, π/Ts), or
        poles for which the inverse map does not exist.
    """
    if method not in D2C_METHODS:
        raise InvalidInputError(f"Unknown d2c method {method!r}; choose one of {D2C_METHODS}.")
    _check_system(sysd, "d2c's sysd")
    if not sysd.isdtime(strict=True):
        raise InvalidInputError("d2c needs a discrete-time system, but sysd is continuous-time.")
    if sysd.dt is True:
        raise InvalidInputError("d2c needs a numeric sampling period, but sysd.dt is True.")
    Ts = _check_sampling_period(sysd.dt)
    if prewarp_rad_s is not None and method != "tustin":
        raise InvalidInputError(f"prewarp_rad_s applies to method 'tustin' only, not {method!r}.")
    w0 = _check_prewarp(prewarp_rad_s, Ts)

    ss_sys = _as_statespace(sysd)
    Ad, Bd, Cd, Dd = (np.asarray(M, dtype=float) for M in (ss_sys.A, ss_sys.B, ss_sys.C, ss_sys.D))
    n, m = Bd.shape
    eig = np.linalg.eigvals(Ad) if n else np.array([])
    if method == "zoh":
        if np.any((np.abs(eig.imag) <= 1e-12 * np.maximum(1.0, np.abs(eig))) & (eig.real <= 0.0)):
            raise InvalidInputError(
                "d2c 'zoh' needs A_d without eigenvalues at 0 or on the negative real axis "
                "(no real continuous equivalent exists)."
            )
        block = np.block([[Ad, Bd], [np.zeros((m, n)), np.eye(m)]])
        log_block = sla.logm(block) / Ts
        if np.max(np.abs(np.imag(log_block)), initial=0.0) > 1e-8 * max(
            1.0, float(np.max(np.abs(log_block), initial=0.0))
        ):
            raise InvalidInputError(
                "d2c 'zoh' found no real matrix logarithm of [[A_d, B_d], [0, I]]."
            )
        log_block = np.real(log_block)
        A, B, C, D = log_block[:n, :n], log_block[:n, n:], Cd, Dd
    else:
        if np.any(np.abs(eig + 1.0) < 1e-10):
            raise InvalidInputError("d2c 'tustin' needs A_d without an eigenvalue at z = -1.")
        h = _tustin_half_step(Ts, w0)
        plus = Ad + np.eye(n)
        A = np.linalg.solve(plus.T, (Ad - np.eye(n)).T).T / h  # (A_d − I)(A_d + I)^{-1} / h
        B = np.linalg.solve(plus, Bd) / h
        C = 2.0 * np.linalg.solve(plus.T, Cd.T).T
        D = Dd - Cd @ np.linalg.solve(plus, Bd)
    return _rebuild(sysd, A, B, C, D, 0, keep_states=True)
