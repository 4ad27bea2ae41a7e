"""Fit a stable, minimum-phase rational D-scale to magnitude data (MATLAB's ``fitmagfrd``).

The D-K iteration computes, at each frequency of a grid, the optimal μ upper-bound scaling
``|d(jω)|`` of each block, then needs a real-rational ``D(s)`` with ``|D(jω)| ≈ |d(jω)|``
such that both ``D`` and ``D⁻¹`` are stable (the plant is multiplied by both).  Only the
magnitude matters, so the fit is done on the log magnitude.

Method
------
The weighted least-squares error of ``ln|D(jω)|`` is minimized over a parametrization that
is stable and minimum-phase by construction: ``D(s) = k ∏ n_i(s)/d_i(s)`` with monic
sections ``s² + 2ζω_n s + ω_n²`` (``ζ > 0``; ``ζ > 1`` is a pair of real roots) and, for odd
order, one ``s + ω_0``.  Box bounds keep every natural frequency within
:data:`ROOT_RANGE_FACTOR` of the grid ends and every damping ratio at or above a floor tied
to the grid spacing, so that no resonance can hide between grid points.  The minimization
is a projected Levenberg–Marquardt iteration, which is local, so each order is started from
several points and the best is kept (successive halving):

- the previous order's fit plus the real pole–zero pairs that lower the error most (an
  exact scan over a log grid of candidate frequencies);
- vector fitting of the complex response whose phase is the minimum phase of the data
  (Bode gain–phase integral, exact for a log magnitude piecewise linear in ``ln ω`` and
  flat outside the grid), unstable poles and zeros reflected into the left half plane;
- SLICOT ``SB10YD`` (the routine behind MATLAB's old ``fitmag``) on the same response.

Overdamped sections whose real roots still fall outside the frequency range are clamped to
it and the gain is refitted.  Every bound that is reached is reported in
:attr:`MagnitudeFit.notes`.  There is no guarantee of the global optimum: on noisy data a
fit may be a few per cent worse in squared log error than the best of many random starts.

The fit and its inverse are realized in state space by whichever of a few forms reproduces
the factored response best on the grid: cascades of first- and second-order sections (the
groupings of roots into sections ranked by a first-order rounding bound), the parallel
form, and those cascades with sections merged into a scaled observer-canonical block.  On
the grid ``|D(jω)|`` is then reproduced to a small multiple of
``ε max(1, D(∞)/|D(jω)|) (1 + Σ_r |r|/|jω − r|)`` relative: the first factor is the
cancellation in ``C (jωI − A)⁻¹B + D(∞)`` that no realization avoids where ``|D(jω)|`` is far
below ``D(∞)``, the second the conditioning of the roots ``r`` themselves.

Errors are reported in dB of magnitude: ``20 log10(|D(jω)| / |d(jω)|)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache

import control as ct
import numpy as np
import slycot

from magrobust.errors import InvalidInputError, SolverError
from magrobust.synthesis.dscale_realization import Sections as _Sections
from magrobust.synthesis.dscale_realization import realization_error, realize
from magrobust.synthesis.dscale_start import (
    ROOT_RANGE_FACTOR,
    minimum_phase_rad,
    vector_fit_roots,
)

__all__ = [
    "FLAT_TOLERANCE_LN",
    "MIN_DAMPING_FLOOR",
    "ROOT_RANGE_FACTOR",
    "MagnitudeFit",
    "fit_dscale",
    "fitmagfrd",
    "minimum_phase_rad",
]

#: Data whose log magnitude deviates from its centre by at most this (natural-log units,
#: about 1e-4 relative, 0.0009 dB) is treated as flat and fitted by a constant.
FLAT_TOLERANCE_LN = 1e-4
#: Absolute floor of the damping ratio of complex poles and zeros.
MIN_DAMPING_FLOOR = 1e-3
_MAX_DAMPING = 1e4
_MAX_LM_ITERATIONS = 200  # final refinement of the best start of each order
_SCOUT_SCHEDULE = (5, 10)  # iterations given to all starts, then to the better half, ...
_GROWTH_STARTS = 3  # pole–zero pairs tried when going up one order
_QUICK_ITERATIONS = 15  # refinement of the intermediate orders on the way to a fixed order
_KINKS_PER_DECADE = 5  # resolution of the scan for those pairs
_DB_PER_NEPER = 20.0 / np.log(10.0)
_REALIZATION_NOTE_RTOL = 1e-6  # a realization less accurate than this is noted


@dataclass(frozen=True, eq=False)
class MagnitudeFit:
    """A stable, minimum-phase SISO system fitted to magnitude data.

    Attributes
    ----------
    system : control.StateSpace
        Continuous-time SISO fit ``D(s)``, biproper, stable and minimum-phase (for its
        accuracy on the grid see the module docstring).
    inverse_system : control.StateSpace
        ``D(s)⁻¹``, also stable and minimum-phase.
    order : int
        Number of states of ``system``.
    gain : float
        High-frequency gain ``D(∞)`` (positive).
    zeros_rad_s, poles_rad_s : numpy.ndarray
        Zeros and poles of ``system`` (rad/s, all with negative real part).
    omega_rad_s : numpy.ndarray
        Frequency grid of the data (rad/s).
    magnitude : numpy.ndarray
        Data ``|d(jω)|`` on the grid.
    fitted_magnitude : numpy.ndarray
        ``|D(jω)|`` on the grid.
    max_error_db, rms_error_db : float
        Maximum and root-mean-square of ``20 log10(|D(jω)|/|d(jω)|)`` over the grid (dB,
        unweighted).
    weighted_max_error_db : float
        Maximum of ``(w/max w) |20 log10(|D(jω)|/|d(jω)|)|`` (dB); equal to
        ``max_error_db`` without a weight.  This is what :func:`fit_dscale` tests.
    min_damping : float
        Damping-ratio floor that was imposed on complex poles and zeros.
    notes : tuple of str
        One sentence per regularization applied (flat data, clamped roots, bounds reached).
    """

    system: ct.StateSpace
    inverse_system: ct.StateSpace
    order: int
    gain: float
    zeros_rad_s: np.ndarray
    poles_rad_s: np.ndarray
    omega_rad_s: np.ndarray
    magnitude: np.ndarray
    fitted_magnitude: np.ndarray
    max_error_db: float
    rms_error_db: float
    weighted_max_error_db: float
    min_damping: float
    notes: tuple[str, ...] = field(default=())


# ---------------------------------------------------------------------------------------------
# Input checking
# ---------------------------------------------------------------------------------------------


def _check_data(omega_rad_s, magnitude, weight):
    omega = np.asarray(omega_rad_s, dtype=float)
    mag = np.asarray(magnitude, dtype=float)
    if omega.ndim != 1 or mag.ndim != 1:
        raise InvalidInputError("omega_rad_s and magnitude must be one-dimensional arrays.")
    if omega.size != mag.size:
        raise InvalidInputError(
            f"omega_rad_s has {omega.size} points but magnitude has {mag.size}; they must match."
        )
    if omega.size < 2:
        raise InvalidInputError("At least two frequency points are needed to fit a D-scale.")
    if not (np.all(np.isfinite(omega)) and np.all(omega > 0)):
        raise InvalidInputError("omega_rad_s must be finite and strictly positive (rad/s).")
    if np.any(np.diff(omega) <= 0):
        raise InvalidInputError("omega_rad_s must be strictly increasing.")
    if not (np.all(np.isfinite(mag)) and np.all(mag > 0)):
        raise InvalidInputError("magnitude must be finite and strictly positive.")
    if weight is None:
        w = np.ones_like(omega)
    else:
        w = np.asarray(weight, dtype=float)
        if w.shape != omega.shape:
            raise InvalidInputError(
                f"weight has shape {w.shape} but omega_rad_s has shape {omega.shape}."
            )
        if not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
            raise InvalidInputError("weight must be finite, non-negative and not all zero.")
    return omega, mag, w / w.max()


def _check_order(order, n_points, name="order"):
    if isinstance(order, bool) or not isinstance(order, int | np.integer):
        raise InvalidInputError(f"{name} must be an integer, got {order!r}.")
    if order < 0:
        raise InvalidInputError(f"{name} must be non-negative, got {order}.")
    if 2 * order + 1 > n_points:
        raise InvalidInputError(
            f"{name} {order} needs at least {2 * order + 1} frequency points, got {n_points}."
        )
    return int(order)


def _default_min_damping(omega):
    # A resonance with damping ζ is about 2ζ wide in ln ω; asking 2ζ ≥ the grid spacing keeps
    # at least one grid point inside its half-power band, so the fit cannot peak unseen.
    spacing = float(np.median(np.diff(np.log(omega))))
    return max(MIN_DAMPING_FLOOR, 0.5 * spacing)


# ---------------------------------------------------------------------------------------------
# Step 3: log-magnitude least squares over stable minimum-phase sections
# ---------------------------------------------------------------------------------------------


def _sections_from_roots(roots, order, bounds):
    """Group ``order`` left-half-plane roots into pairs and at most one single."""
    roots = np.asarray(roots, dtype=complex)
    lo, hi, zeta_lo, zeta_hi = bounds
    is_real = np.abs(roots.imag) <= 1e-9 * np.abs(roots)
    upper = roots[~is_real & (roots.imag > 0)]
    real = np.clip(np.sort(np.abs(roots[is_real].real)), lo, hi)
    single, real = (real[-1:], real[:-1]) if real.size % 2 else (real[:0], real)
    wn = np.concatenate([np.abs(upper), np.sqrt(real[0::2] * real[1::2])])
    zeta = np.concatenate(
        [
            -upper.real / np.abs(upper),
            (real[0::2] + real[1::2]) / (2.0 * np.sqrt(real[0::2] * real[1::2])),
        ]
    )
    if wn.size != order // 2 or single.size != order % 2:
        raise SolverError("A starting root set has the wrong number of roots.")
    return _Sections(np.clip(wn, lo, hi), np.clip(zeta, zeta_lo, zeta_hi), single)


def _pack(log_gain, zeros: _Sections, poles: _Sections):
    """Parameters ``[ln k, ln ω_n (zeros, poles), ln ζ (zeros, poles), ln ω_0 (zero, pole)]``."""
    return np.concatenate(
        [
            [log_gain],
            np.log(np.concatenate([zeros.pair_wn, poles.pair_wn])),
            np.log(np.concatenate([zeros.pair_zeta, poles.pair_zeta])),
            np.log(np.concatenate([zeros.single, poles.single])),
        ]
    )


def _unpack(x, order):
    n_pairs, n_single = order // 2, order % 2
    wn = np.exp(x[1 : 1 + 2 * n_pairs])
    zeta = np.exp(x[1 + 2 * n_pairs : 1 + 4 * n_pairs])
    single = np.exp(x[1 + 4 * n_pairs :])
    zeros = _Sections(wn[:n_pairs], zeta[:n_pairs], single[:n_single])
    poles = _Sections(wn[n_pairs:], zeta[n_pairs:], single[n_single:])
    return x[0], zeros, poles


@lru_cache(maxsize=16)
def _layout(order):
    """Index slices and constant vectors of the packed parameters of one order."""
    n_pairs, n_single = order // 2, order % 2
    pairs = slice(1, 1 + 2 * n_pairs)
    dampings = slice(1 + 2 * n_pairs, 1 + 4 * n_pairs)
    singles = slice(1 + 4 * n_pairs, 1 + 4 * n_pairs + 2 * n_single)
    sign = np.repeat([1.0, -1.0, 1.0, -1.0], [n_pairs, n_pairs, n_single, n_single])
    quad = np.repeat([1.0, 0.0], [2 * n_pairs, 2 * n_single])
    return pairs, dampings, singles, sign, quad, 2 * n_pairs


def _log_model(x, order, w2, jacobian=True):
    """``ln|D(jω)|`` on the grid and, optionally, its Jacobian w.r.t. the packed parameters.

    Frequencies are normalized.  Each section contributes ``½ ln Q(ω²)`` with
    ``Q = ω⁴ + (4ζ² − 2)ω_n² ω² + ω_n⁴`` for a pair and ``Q = ω² + ω_0²`` for a single.
    """
    pairs, dampings, singles, sign, quad, n_p = _layout(order)
    wn2 = np.exp(2.0 * x[pairs])
    zeta2 = np.exp(2.0 * x[dampings])
    single2 = np.exp(2.0 * x[singles])
    lin = np.concatenate([(4.0 * zeta2 - 2.0) * wn2, np.ones(single2.size)])
    const = np.concatenate([wn2 * wn2, single2])
    col = w2[:, None]
    q = col * (col * quad + lin) + const
    value = x[0] + 0.5 * (np.log(q) @ sign)
    if not jacobian:
        return value, None
    inv_q = sign / q
    jac = np.empty((w2.size, x.size))
    jac[:, 0] = 1.0
    jac[:, pairs] = (col * lin[:n_p] + 2.0 * const[:n_p]) * inv_q[:, :n_p]
    jac[:, dampings] = (col * (4.0 * zeta2 * wn2)) * inv_q[:, :n_p]
    jac[:, singles] = single2 * inv_q[:, n_p:]
    return value, jac


def _refine(x0, order, w2, target, sqrt_w, box, max_iterations):
    """Levenberg–Marquardt on the weighted log-magnitude residual, projected on the box.

    A variable on a bound that the gradient pushes outward is frozen for the step (active
    set).  Returns ``(x, cost)``, ``cost`` the weighted sum of squared log errors.
    """
    lower, upper = box
    x = np.clip(x0, lower, upper)

    def evaluate(x):
        value, jac = _log_model(x, order, w2)
        return sqrt_w * (value - target), sqrt_w[:, None] * jac

    r, jac = evaluate(x)
    cost = float(r @ r)
    damping = 1e-3
    # Stop once the weighted RMS log error is below 1e-8 (1e-7 dB): nothing useful is left
    # to fit, and over-parametrized fits of exact data converge only linearly.
    cost_floor = (1e-8) ** 2 * float(sqrt_w @ sqrt_w)
    for _ in range(max_iterations):
        if cost <= cost_floor:
            break
        grad = jac.T @ r
        free = ~(((x <= lower) & (grad > 0)) | ((x >= upper) & (grad < 0)))
        jf = jac[:, free]
        normal = jf.T @ jf
        diag = np.diag(np.diag(normal) + 1e-12 * np.trace(normal))
        while damping < 1e10:
            x_new = x.copy()
            x_new[free] += np.linalg.solve(normal + damping * diag, -grad[free])
            x_new = np.clip(x_new, lower, upper)
            r_new, jac_new = evaluate(x_new)
            cost_new = float(r_new @ r_new)
            if cost_new < cost:
                break
            damping *= 10.0
        else:
            break
        gain = (cost - cost_new) / cost
        moved = np.max(np.abs(x_new - x))
        x, r, jac, cost = x_new, r_new, jac_new, cost_new
        damping = max(damping / 10.0, 1e-9)
        if gain <= 1e-6 or moved <= 1e-9:
            break
    if not np.all(np.isfinite(x)) or not np.isfinite(cost):
        raise SolverError("The magnitude fit diverged to non-finite parameters.")
    return x, cost


def _growth_candidates(problem, x, order, count):
    """Starts for ``order + 1``: the fit ``x`` plus the ``count`` best real pole–zero pairs.

    Adding a real zero at ``a`` and a real pole at ``b`` adds ``h_a − h_b`` to ``ln|D|``
    with ``h_c = ½ ln(1 + ω²/c²)``; with the gain refitted, the weighted cost of every
    ``(a, b)`` on a log grid follows from two Gram products, so the scan is exact and cheap.
    """
    log_fit = np.full_like(problem.w2, x[0]) if order == 0 else _log_model(x, order, problem.w2)[0]
    w = problem.w / problem.w.sum()
    centred = problem.kinks - w @ problem.kinks
    err = (problem.log_mag - log_fit) - w @ (problem.log_mag - log_fit)
    v = centred.T @ (w * err)
    gram = centred.T @ (w[:, None] * centred)
    g = np.diag(gram)
    cost = -2.0 * v[:, None] + 2.0 * v[None, :] + g[:, None] + g[None, :] - 2.0 * gram
    np.fill_diagonal(cost, np.inf)
    if order == 0:
        zeros = poles = np.zeros(0, dtype=complex)
    else:
        _, zs, ps = _unpack(x, order)
        zeros, poles = zs.roots(), ps.roots()
    starts = []
    for flat in np.argsort(cost, axis=None)[: 8 * count]:
        a, b = np.unravel_index(flat, cost.shape)
        if any(abs(a - a0) <= 2 and abs(b - b0) <= 2 for a0, b0 in starts):
            continue  # keep the starts apart
        starts.append((a, b))
        if len(starts) == count:
            break
    out = []
    for a, b in starts:
        z = np.append(zeros, -problem.kink_freqs[a]) * problem.w_c
        p = np.append(poles, -problem.kink_freqs[b]) * problem.w_c
        out.append(problem.start_from_roots(z, p, order + 1))
    return out


# ---------------------------------------------------------------------------------------------
# Step 4: clamping and realization
# ---------------------------------------------------------------------------------------------


def _clamp_real_pairs(sec: _Sections, lo, hi):
    """Clamp the real roots of overdamped sections to [lo, hi]; return sections, changed flag."""
    wn, zeta = sec.pair_wn.copy(), sec.pair_zeta.copy()
    over = zeta > 1.0
    spread = np.sqrt(np.maximum(zeta[over] ** 2 - 1.0, 0.0))
    r_fast = np.clip(wn[over] * (zeta[over] + spread), lo, hi)
    r_slow = np.clip(wn[over] / (zeta[over] + spread), lo, hi)
    new_wn = np.sqrt(r_fast * r_slow)
    new_zeta = np.maximum((r_fast + r_slow) / (2.0 * new_wn), 1.0)
    changed = bool(np.any(np.abs(new_wn - wn[over]) > 1e-12 * wn[over]))
    changed |= bool(np.any(np.abs(new_zeta - zeta[over]) > 1e-12 * zeta[over]))
    wn[over], zeta[over] = new_wn, new_zeta
    return _Sections(wn, zeta, sec.single), changed


def _magnitude(gain, zeros: _Sections, poles: _Sections, w):
    """``|D(jω)|`` at normalized frequencies ``w``, as a product of exactly evaluated factors.

    ``|jω − r|² = (ω_n² − ω²)² + (2ζω_nω)²`` for a pair with ``ω_n² − ω²`` formed as
    ``(ω_n − ω)(ω_n + ω)``, so lightly damped factors lose no digits near resonance.
    """

    def squared(sec):
        col = w[:, None]
        detune = (sec.pair_wn - col) * (sec.pair_wn + col)
        pairs = detune * detune + (2.0 * sec.pair_zeta * sec.pair_wn * col) ** 2
        return np.hstack([pairs, col * col + sec.single**2])

    return gain * np.prod(np.sqrt(squared(zeros) / squared(poles)), axis=1)


# ---------------------------------------------------------------------------------------------
# Public functions
# ---------------------------------------------------------------------------------------------


class _Problem:
    """Normalized data shared by the fits of several orders."""

    def __init__(self, omega, mag, w, min_damping):
        self.omega, self.mag, self.w = omega, mag, w
        self.w_c = float(np.sqrt(omega[0] * omega[-1]))  # frequencies are divided by this
        self.w2 = (omega / self.w_c) ** 2
        self.log_mag = np.log(mag)
        self.sqrt_w = np.sqrt(w)
        self.lo = omega[0] / self.w_c / ROOT_RANGE_FACTOR
        self.hi = omega[-1] / self.w_c * ROOT_RANGE_FACTOR
        self.min_damping = _default_min_damping(omega) if min_damping is None else min_damping
        self.bounds = (self.lo, self.hi, self.min_damping, _MAX_DAMPING)
        decades = np.log10(self.hi / self.lo)
        self.kink_freqs = np.geomspace(
            self.lo, self.hi, int(np.ceil(_KINKS_PER_DECADE * decades)) + 1
        )
        self.kinks = 0.5 * np.log1p(self.w2[:, None] / self.kink_freqs[None, :] ** 2)
        self._response = None

    def centre(self):
        return float(self.w @ self.log_mag / self.w.sum())

    def is_flat(self):
        return bool(np.max(np.abs(self.log_mag - self.centre())) <= FLAT_TOLERANCE_LN)

    def box(self, order):
        n_pairs, n_single = order // 2, order % 2
        reps = [1, 2 * n_pairs, 2 * n_pairs, 2 * n_single]
        lower = np.repeat(
            [-np.inf, np.log(self.lo), np.log(self.min_damping), np.log(self.lo)], reps
        )
        upper = np.repeat([np.inf, np.log(self.hi), np.log(_MAX_DAMPING), np.log(self.hi)], reps)
        return lower, upper

    def start_from_roots(self, zeros_rad_s, poles_rad_s, order):
        zeros = _sections_from_roots(zeros_rad_s / self.w_c, order, self.bounds)
        poles = _sections_from_roots(poles_rad_s / self.w_c, order, self.bounds)
        return self.with_best_gain(_pack(0.0, zeros, poles), order)

    def with_best_gain(self, x, order):
        x = x.copy()
        x[0] = 0.0
        rest = _log_model(x, order, self.w2, jacobian=False)[0]
        x[0] = self.w @ (self.log_mag - rest) / self.w.sum()
        return x

    def refine(self, x0, order, max_iterations):
        return _refine(
            x0, order, self.w2, self.log_mag, self.sqrt_w, self.box(order), max_iterations
        )

    def response(self):
        """Complex minimum-phase response consistent with the magnitude."""
        if self._response is None:
            self._response = self.mag * np.exp(1j * minimum_phase_rad(self.omega, self.mag))
        return self._response

    def vector_fit_start(self, order):
        poles, zeros = vector_fit_roots(self.omega / self.w_c, self.response(), self.w, order)
        return self.start_from_roots(zeros * self.w_c, poles * self.w_c, order)

    def slicot_start(self, order):
        """Start from SLICOT ``SB10YD`` (the fit of MATLAB's old ``fitmag``), if it works."""
        h = self.response()
        try:
            a, b, c, d = slycot.sb10yd(
                0, 1, h.size, h.real.copy(), h.imag.copy(), self.omega.copy(), order, 0.0
            )[-4:]
        except (slycot.exceptions.SlycotError, ValueError):
            return None
        if a.shape != (order, order) or not np.isfinite(d[0, 0]) or d[0, 0] == 0.0:
            return None
        poles = np.linalg.eigvals(a)
        zeros = np.linalg.eigvals(a - b @ c / d[0, 0])
        reflect = lambda r: -np.abs(r.real) + 1j * r.imag  # noqa: E731
        return self.start_from_roots(reflect(zeros), reflect(poles), order)

    def fits(self, max_order, quick_below=0):
        """Yield ``(order, x)`` for orders 1…max_order, each started from the previous one.

        Orders below ``quick_below`` only serve as stepping stones: one growth start, a short
        refinement.
        """
        x = np.array([self.centre()])
        for order in range(1, max_order + 1):
            if order < quick_below:
                start = _growth_candidates(self, x, order - 1, 1)[0]
                x, _ = self.refine(start, order, _QUICK_ITERATIONS)
                yield order, x
                continue
            starts = _growth_candidates(self, x, order - 1, _GROWTH_STARTS)
            for make_start in (self.vector_fit_start, self.slicot_start):
                try:
                    start = make_start(order)
                except (np.linalg.LinAlgError, SolverError):
                    continue  # the other starts suffice
                if start is not None and np.all(np.isfinite(start)):
                    starts.append(start)
            # Successive halving: a few iterations for every start, more for the better half.
            for iterations in _SCOUT_SCHEDULE:
                scouted = sorted(
                    (self.refine(x0, order, iterations) for x0 in starts), key=lambda t: t[1]
                )
                starts = [x0 for x0, _ in scouted[: max(1, len(scouted) // 2)]]
            x, _ = self.refine(starts[0], order, _MAX_LM_ITERATIONS)
            yield order, x

    def bound_notes(self, zeros: _Sections, poles: _Sections):
        """Sentences naming the bounds that the fitted roots reached."""
        notes = []
        magnitudes = np.abs(np.concatenate([zeros.roots(), poles.roots()]))
        if np.any(magnitudes <= self.lo * (1 + 1e-6)) or np.any(magnitudes >= self.hi * (1 - 1e-6)):
            notes.append(
                f"A pole or zero reached the frequency limit [{self.lo * self.w_c:.3g}, "
                f"{self.hi * self.w_c:.3g}] rad/s ({ROOT_RANGE_FACTOR:g}x beyond the grid ends)."
            )
        zetas = np.concatenate([zeros.pair_zeta, poles.pair_zeta])
        if np.any(zetas <= self.min_damping * (1 + 1e-6)):
            notes.append(
                f"A complex pole or zero reached the damping floor ζ = {self.min_damping:.3g}."
            )
        return notes

    def finish(self, x, order, notes=()):
        """The fit of parameters ``x``, not yet realized (see :meth:`realized`)."""
        notes = list(notes)
        if order == 0:
            log_gain = float(x[0])
            zeros = poles = _Sections(np.zeros(0), np.zeros(0), np.zeros(0))
        else:
            _, zeros, poles = _unpack(x, order)
            zeros, z_changed = _clamp_real_pairs(zeros, self.lo, self.hi)
            poles, p_changed = _clamp_real_pairs(poles, self.lo, self.hi)
            if z_changed or p_changed:
                notes.append(
                    f"Real poles or zeros beyond {ROOT_RANGE_FACTOR:g}x the grid ends were "
                    "clamped to that range and the gain refitted."
                )
                x = self.with_best_gain(_pack(0.0, zeros, poles), order)
            notes += self.bound_notes(zeros, poles)
            log_gain = float(x[0])
        gain = float(np.exp(log_gain))
        fitted = _magnitude(gain, zeros, poles, self.omega / self.w_c)
        err_db = _DB_PER_NEPER * np.log(fitted / self.mag)
        fit = MagnitudeFit(
            system=None,
            inverse_system=None,
            order=order,
            gain=gain,
            zeros_rad_s=zeros.roots() * self.w_c,
            poles_rad_s=poles.roots() * self.w_c,
            omega_rad_s=self.omega.copy(),
            magnitude=self.mag.copy(),
            fitted_magnitude=fitted,
            max_error_db=float(np.max(np.abs(err_db))),
            rms_error_db=float(np.sqrt(np.mean(err_db**2))),
            weighted_max_error_db=float(np.max(self.w * np.abs(err_db))),
            min_damping=float(self.min_damping),
            notes=tuple(notes),
        )
        return _Finished(fit, zeros, poles)

    def realized(self, finished: _Finished) -> MagnitudeFit:
        """The fit with its state-space system and inverse."""
        gain = finished.fit.gain
        system = realize(gain, finished.zeros, finished.poles, self.w_c, self.omega)
        inverse = realize(1.0 / gain, finished.poles, finished.zeros, self.w_c, self.omega)
        fitted = finished.fit.fitted_magnitude
        error = max(
            realization_error(system, self.omega, fitted),
            realization_error(inverse, self.omega, 1.0 / fitted),
        )
        notes = finished.fit.notes
        if error > _REALIZATION_NOTE_RTOL:
            spread = float(np.max(np.maximum(gain / fitted, fitted / gain)))
            notes += (
                f"The state-space realization reproduces the fitted magnitude only to "
                f"{error:.1g} relative on the grid: |D(jω)| and D(∞) differ by up to "
                f"{spread:.1g}×, and C(jωI − A)⁻¹B + D(∞) cancels in double precision.",
            )
        return replace(finished.fit, system=system, inverse_system=inverse, notes=notes)


@dataclass(frozen=True)
class _Finished:
    """A fit whose realization is still to be built (only the selected one is)."""

    fit: MagnitudeFit
    zeros: _Sections
    poles: _Sections


def _check_damping(min_damping):
    if min_damping is None:
        return None
    if not (np.isfinite(min_damping) and 0 < min_damping < 1):
        raise InvalidInputError(f"min_damping must be in (0, 1), got {min_damping!r}.")
    return float(min_damping)


def fitmagfrd(omega_rad_s, magnitude, order, *, weight=None, min_damping=None) -> MagnitudeFit:
    """Fit a stable, minimum-phase system of a given order to magnitude data.

    The weighted least-squares error of ``ln|D(jω)|`` is minimized (see the module
    docstring for the method); the result and its inverse are stable.

    Parameters
    ----------
    omega_rad_s : array_like
        Strictly increasing positive frequencies (rad/s).
    magnitude : array_like
        Positive magnitudes ``|d(jω)|`` on the grid.
    order : int
        Number of poles (= number of zeros) of the fit, ``0 ≤ order``, with at least
        ``2 order + 1`` grid points.
    weight : array_like, optional
        Non-negative weight of each frequency's squared log error (default uniform).
    min_damping : float, optional
        Floor of the damping ratio of complex poles and zeros, in (0, 1); default is half
        the median spacing of ``ln ω`` (at least :data:`MIN_DAMPING_FLOOR`).

    Returns
    -------
    MagnitudeFit
        The fit.  Its order is lower than ``order`` only when the data are flat (constant to
        :data:`FLAT_TOLERANCE_LN`), in which case a constant is returned.

    Raises
    ------
    InvalidInputError
        Bad grid, magnitudes, weight, order or damping floor.
    SolverError
        The fit failed numerically.
    """
    omega, mag, w = _check_data(omega_rad_s, magnitude, weight)
    order = _check_order(order, omega.size)
    problem = _Problem(omega, mag, w, _check_damping(min_damping))
    if order == 0 or problem.is_flat():
        notes = () if order == 0 else ("The data are flat, so a constant was fitted.",)
        return problem.realized(problem.finish(np.array([problem.centre()]), 0, notes))
    for fitted_order, x in problem.fits(order, quick_below=order):
        if fitted_order == order:
            return problem.realized(problem.finish(x, order))
    raise SolverError(f"The order-{order} magnitude fit produced no result.")  # unreachable


def fit_dscale(
    omega_rad_s, magnitude, *, max_order=5, rel_tol=0.05, weight=None, min_damping=None
) -> MagnitudeFit:
    """Fit a D-scale with automatic order selection.

    Orders ``0, 1, …, max_order`` are fitted in turn, each started from the previous one
    (so the least-squares error does not grow with the order) and from vector fitting.
    The first whose weighted maximum error ``max (w/max w)|ln(|D|/|d|)|`` is at most
    ``ln(1 + rel_tol)`` is returned; if none is, the order with the smallest such error
    (the lowest one within 1 % of the smallest).

    Parameters
    ----------
    omega_rad_s, magnitude, weight, min_damping
        As in :func:`fitmagfrd`.
    max_order : int, optional
        Highest order tried (default 5).
    rel_tol : float, optional
        Accepted relative magnitude error where the weight is largest (default 0.05, that
        is 5 %, about 0.42 dB); where the weight is smaller the error may be proportionally
        larger.

    Returns
    -------
    MagnitudeFit
        The selected fit.

    Raises
    ------
    InvalidInputError
        Bad grid, magnitudes, weight, ``max_order``, ``rel_tol`` or damping floor.
    SolverError
        A fit failed numerically.
    """
    omega, mag, w = _check_data(omega_rad_s, magnitude, weight)
    max_order = _check_order(max_order, omega.size, name="max_order")
    if not (isinstance(rel_tol, int | float) and np.isfinite(rel_tol) and rel_tol > 0):
        raise InvalidInputError(f"rel_tol must be a positive number, got {rel_tol!r}.")
    problem = _Problem(omega, mag, w, _check_damping(min_damping))
    tolerance_db = _DB_PER_NEPER * np.log1p(rel_tol)
    candidates = [problem.finish(np.array([problem.centre()]), 0)]
    if candidates[0].fit.weighted_max_error_db <= tolerance_db:
        return problem.realized(candidates[0])
    for order, x in problem.fits(max_order):
        finished = problem.finish(x, order)
        if finished.fit.weighted_max_error_db <= tolerance_db:
            return problem.realized(finished)
        candidates.append(finished)
    smallest = min(c.fit.weighted_max_error_db for c in candidates)
    return problem.realized(
        next(c for c in candidates if c.fit.weighted_max_error_db <= 1.01 * smallest)
    )
