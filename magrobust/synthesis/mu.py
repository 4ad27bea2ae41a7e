"""Structured singular value μ: ``mussv``, MATLAB-compatible, with both bounds always.

For M and a block structure Δ (MATLAB ``mussv`` format, see
:mod:`magrobust.synthesis.blocks`),

    μ(M) = 1 / min{ σ̄(Δ) : Δ structured, det(I - M Δ) = 0 }   (0 when no Δ makes it singular).

:func:`mussv` returns a certified upper bound with the scalings that prove it and a certified
lower bound with the perturbation Δ that proves it:

* complex structures whose blocks are full or 1×1 scalars: the optimal per-block D scaling
  (Osborne start, power-iteration scaling, BFGS on log d; exact for 2·#full + #scalar ≤ 3,
  Packard & Doyle 1993) and the Packard-Doyle power iteration, vectorized over frequency;
* one repeated complex scalar block: μ = ρ(M) (eigen-decomposition);
* repeated complex scalars or real blocks otherwise: the D-G LMI bound (Fan, Tits & Doyle
  1991) with Clarabel, started from the complex bound, and a local search over the real
  parameters for the lower bound.

Every bound is computed on the balanced matrix D M D⁻¹, D = diag(d_i I) one scalar per block
(so D commutes with Δ and μ is unchanged) from Osborne balancing of the block norms run to
convergence: badly scaled M are conditioned for the LMI solver and the local searches, and a
commuting rescaling of M gives the same balanced matrix, so the same bounds.  The scalings
returned certify the bounds for M itself.  Where the D-G LMI solver fails at a frequency,
the upper bound there is the complex-μ D-scaled bound (valid, more conservative) and
``fallback`` is True.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from magrobust.errors import InvalidInputError
from magrobust.synthesis.blocks import (
    COMPLEX_SCALAR,
    FULL,
    REAL,
    BlockStructure,
    as_matrix_stack,
    parse_blocks,
    scalar_d_matrices,
)
from magrobust.synthesis.mu_lmi import LmiUpperBound
from magrobust.synthesis.mu_lower import certify_delta, mixed_local_search, screened_starts
from magrobust.synthesis.mu_upper import (
    ScalarDScaleResult,
    complex_dscale_bounds,
    osborne_start,
    power_bounds,
    scalar_dscale_upper,
    sigma_max,
)

__all__ = ["MuBounds", "ScalarDScaleResult", "mussv", "scalar_dscale_upper"]

_METHODS = ("auto", "dscale", "lmi")


@dataclass(frozen=True)
class MuBounds:
    """Bounds of μ with their certificates.

    Arrays carry a leading frequency axis of length K when M was a stack ``(K, n_z, n_w)``;
    for one matrix the bounds are floats and the axis is dropped.  n_z = ΣC (rows of M) and
    n_w = ΣR (columns of M).

    Attributes
    ----------
    upper : float or ndarray (K,)
        Certified upper bound of μ.
    lower : float or ndarray (K,)
        Certified lower bound of μ (0 where no destabilizing Δ was found).
    dl : ndarray (K, n_z, n_z)
        Left scaling D_l (acts on the rows of M) and
    dr : ndarray (K, n_w, n_w)
        right scaling D_r (acts on the columns of M), commuting with the structure.  They
        certify ``upper``: the matrix
        ``M^H D_l^H D_l M + j (M^H g - g^H M) - upper² D_r^H D_r`` is negative semidefinite
        (up to rounding).  Without real blocks g = 0 and this reads
        σ̄(D_l M D_r⁻¹) ≤ upper.
    g : ndarray (K, n_z, n_w) or None
        The G scaling of the mixed bound (non-zero on the real blocks only); None when the
        structure has no real block.
    d_blocks : ndarray (K, m) or None
        Per-block scalar scalings d_i with D_l = diag(d_i I_Ci), D_r = diag(d_i I_Ri), the
        last block's d equal to 1; None when the certifying D is not scalar per block
        (repeated scalar blocks, or the LMI bound).
    delta : ndarray (K, n_w, n_z)
        Worst-case perturbation in the structure: σ̄(delta) = 1/lower and
        det(I - M delta) = 0 up to rounding (zero matrix where lower = 0).
    blocks : tuple of tuple of int
        The block structure normalized to MATLAB rows.
    method : str
        ``"dscale"``, ``"spectral_radius"`` or ``"lmi"``: how the upper bound was obtained.
    fallback : bool or ndarray (K,) of bool
        True where the D-G LMI solver failed, so that ``upper`` is the complex-μ D-scaled
        bound σ̄(D M D⁻¹) instead: still a certified upper bound, but more conservative for
        real or repeated blocks.  Always False for the other methods.
    """

    upper: float | np.ndarray
    lower: float | np.ndarray
    dl: np.ndarray
    dr: np.ndarray
    g: np.ndarray | None
    d_blocks: np.ndarray | None
    delta: np.ndarray
    blocks: tuple
    method: str
    fallback: bool | np.ndarray = False


# Osborne balancing to this change of log d per sweep: the balanced matrices of M and of a
# commuting rescaling D M D⁻¹ then agree to about this relative accuracy.
_BALANCE_TOL = 1e-8
_BALANCE_SWEEPS = 200


def mussv(M, blocks, *, tol=1e-4, method="auto", seed=0) -> MuBounds:
    """Upper and lower bounds of the structured singular value (MATLAB ``mussv``).

    Parameters
    ----------
    M : array_like, complex, shape (n_z, n_w) or (K, n_z, n_w)
        One matrix or a frequency stack ``M[k, :, :]`` (for example a frequency response).
        As in MATLAB, M has ΣC rows and ΣR columns, where block i of Δ is R_i × C_i.
    blocks : array_like of int, shape (m, 2)
        MATLAB block structure: ``[-N, 0]`` repeated real scalar δ I_N, ``[N, 0]`` repeated
        complex scalar δ I_N (``[1, 0]`` a complex scalar), ``[R, C]`` full complex R × C block.
    tol : float
        Relative gap between the bounds at which the refinement stops (default 1e-4).
    method : {"auto", "dscale", "lmi"}
        ``"auto"`` picks the fastest exact-enough bound for the structure; ``"dscale"`` forces
        the per-block scalar D bound (fast, conservative for repeated or real blocks);
        ``"lmi"`` forces the D-G LMI bound.
    seed : int
        Seed of the random power-iteration starts (results are deterministic for a seed).

    Returns
    -------
    MuBounds

    Raises
    ------
    InvalidInputError
        For a malformed block structure, an M that does not fit it, non-finite entries, or
        unknown options.
    """
    if method not in _METHODS:
        raise InvalidInputError(f"method must be one of {_METHODS}, got {method!r}.")
    if not (isinstance(tol, numbers.Real) and np.isfinite(tol) and 0 < tol < 1):
        raise InvalidInputError(f"tol must be a number in (0, 1), got {tol!r}.")
    structure = parse_blocks(blocks)
    stack, single = as_matrix_stack(M, structure)
    kinds = {b.kind for b in structure.blocks}
    if (
        method == "auto"
        and len(structure.blocks) == 1
        and structure.blocks[0].kind == COMPLEX_SCALAR
    ):
        result = _spectral_radius_bounds(stack, structure)
        if result is not None:
            return _finish(result, single)
    # Balance: every bound below is computed for B = D_b M D_b⁻¹, D_b = diag(d_i I).
    log_balance = osborne_start(stack, structure, sweeps=_BALANCE_SWEEPS, tol=_BALANCE_TOL)
    bz, bw = scalar_d_matrices(structure, np.exp(log_balance))
    balanced = bz @ stack @ np.linalg.inv(bw)
    base = complex_dscale_bounds(balanced, structure, tol=tol, seed=seed)
    dz, dw = scalar_d_matrices(structure, np.exp(base.log_d))
    use_lmi = method == "lmi" or (method == "auto" and not (kinds <= {FULL}))
    fallback = np.zeros(stack.shape[0], dtype=bool)
    if not use_lmi:
        lower, delta = base.lower, base.delta
        if structure.has_real:
            lower, delta = _mixed_lower(balanced, structure, base.delta)
        d_blocks = np.exp(base.log_d + log_balance)
        fields = dict(
            upper=base.upper,
            lower=lower,
            dl=dz @ bz,
            dr=dw @ bw,
            g=None,
            delta=delta,
            d_blocks=d_blocks / d_blocks[:, -1:],
            method="dscale",
            fallback=fallback,
        )
        return _finish(fields, single, structure)
    upper, lower, delta, Dz, Dw, G = _lmi_bounds(balanced, structure, base, tol)
    # A valid upper bound is never below the constructed lower bound: where the LMI's is, its
    # certificate did not hold in floating point (seen on badly scaled cases with other BLAS
    # kernels), so it is dropped like a failed LMI.
    upper = np.where(np.isfinite(upper) & (upper < lower), np.inf, upper)
    # Where the LMI failed (inf) the complex-μ scalar-D bound stands in, flagged.
    fallback = ~np.isfinite(upper)
    # The LMI bound is certified by its own (D, G); keep the scalar-D bound where it is lower.
    keep = base.upper <= upper
    upper = np.where(keep, base.upper, upper)
    Dz[keep] = dz[keep] @ dz[keep]
    Dw[keep] = dw[keep] @ dw[keep]
    G[keep] = 0.0
    # Back to M: M^H (B_z Dz B_z) M + j (M^H (B_z G B_w) - ...) ⪯ β² B_w Dw B_w.
    fields = dict(
        upper=upper,
        lower=lower,
        dl=_sqrtm_stack(Dz) @ bz,
        dr=_sqrtm_stack(Dw) @ bw,
        g=bz @ G @ bw if structure.has_real else None,
        delta=delta,
        d_blocks=None,
        method="lmi",
        fallback=fallback,
    )
    return _finish(fields, single, structure)


def _lmi_bounds(stack, structure: BlockStructure, base, tol):
    """Per frequency: mixed lower bound (if real blocks) and the D-G LMI upper bound."""
    K = stack.shape[0]
    solver = LmiUpperBound(structure)
    upper = np.empty(K)
    lower, delta = base.lower.copy(), base.delta.copy()
    Dz = np.empty((K, structure.n_z, structure.n_z), dtype=complex)
    Dw = np.empty((K, structure.n_w, structure.n_w), dtype=complex)
    G = np.zeros((K, structure.n_z, structure.n_w), dtype=complex)
    rng = np.random.default_rng(1)
    previous = None
    for k in range(K):
        if structure.has_real:
            # Warm start from the previous frequency's worst case first; more starts only
            # where a gap remains after the upper bound.
            first = [previous] if previous is not None else []
            first.append(_project_real(structure, base.delta[k], False))
            lower[k], delta[k] = mixed_local_search(stack[k], structure, first)
        dw_start = np.diag(np.exp(2 * base.log_d[k, structure.w_block_index()]))
        beta, dz, dw, g = solver.solve(stack[k], base.upper[k], lower[k], tol, dw_start)
        if np.isfinite(beta):
            upper[k], Dz[k], Dw[k], G[k] = beta, dz, dw, g
        else:  # no SDP step succeeded: the caller falls back on the scalar-D bound
            upper[k], Dz[k], Dw[k] = np.inf, np.eye(structure.n_z), np.eye(structure.n_w)
        if structure.has_real and upper[k] > lower[k] * (1 + tol):
            more = [_project_real(structure, base.delta[k], True)]
            if lower[k] == 0:
                more += [_random_real_start(structure, base.delta[k], rng) for _ in range(3)]
            more += screened_starts(stack[k], structure, base.delta[k], rng, lower[k])
            lo, de = mixed_local_search(stack[k], structure, more, max_starts=len(more))
            if lo > lower[k]:
                lower[k], delta[k] = lo, de
        if lower[k] > 0:
            previous = delta[k]
    if not structure.has_real:
        # Packard-Doyle: restart the power iteration from the LMI bound's singular vectors.
        idx = np.flatnonzero(upper > lower * (1 + tol))
        if idx.size:
            b = np.empty((idx.size, structure.n_w), dtype=complex)
            for j, k in enumerate(idx):
                dz, dw = _sqrtm(Dz[k]), _sqrtm(Dw[k])
                _, _, vh = np.linalg.svd(dz @ stack[k] @ np.linalg.inv(dw))
                b[j] = np.linalg.solve(dw, vh[0].conj())
            starts = [b] + [
                rng.standard_normal(b.shape) + 1j * rng.standard_normal(b.shape) for _ in range(3)
            ]
            lo, de, _ = power_bounds(stack[idx], structure, starts, 150)
            better = lo > lower[idx]
            lower[idx[better]], delta[idx[better]] = lo[better], de[better]
    return upper, lower, delta, Dz, Dw, G


def _mixed_lower(stack, structure: BlockStructure, complex_delta):
    """Mixed lower bound alone (for the "dscale" method), warm-started across frequencies."""
    K = stack.shape[0]
    lower = np.zeros(K)
    delta = np.zeros_like(complex_delta)
    rng = np.random.default_rng(1)
    previous = None
    for k in range(K):
        starts = [previous] if previous is not None else []
        starts.append(_project_real(structure, complex_delta[k], False))
        starts.append(_project_real(structure, complex_delta[k], True))
        starts += [_random_real_start(structure, complex_delta[k], rng) for _ in range(2)]
        lower[k], delta[k] = mixed_local_search(stack[k], structure, starts)
        more = screened_starts(stack[k], structure, complex_delta[k], rng, lower[k])
        if more:
            lo, de = mixed_local_search(stack[k], structure, more, len(more))
            if lo > lower[k]:
                lower[k], delta[k] = lo, de
        if lower[k] > 0:
            previous = delta[k]
    return lower, delta


def _project_real(structure, delta, use_sign):
    out = delta.copy()
    for b in structure.blocks:
        if b.kind == REAL:
            c = delta[b.w_slice, b.z_slice][0, 0]
            r = np.sign(c.real) * abs(c) if use_sign else c.real
            out[b.w_slice, b.z_slice] = r * np.eye(b.rows)
    return out


def _random_real_start(structure, delta, rng):
    out = delta.copy()
    scale = max(np.abs(delta).max(), 1e-12)
    for b in structure.blocks:
        if b.kind == REAL:
            out[b.w_slice, b.z_slice] = scale * rng.uniform(-1, 1) * np.eye(b.rows)
    return out


def _spectral_radius_bounds(stack, structure):
    """μ = ρ(M) for one repeated complex scalar block; None if M is too close to defective."""
    lam, V = np.linalg.eig(stack)
    cond = np.linalg.cond(V)
    if not np.all(cond < 1e8):
        return None
    K = stack.shape[0]
    k = np.argmax(np.abs(lam), axis=1)
    top = lam[np.arange(K), k]
    Vinv = np.linalg.inv(V)
    n = stack.shape[1]
    delta_unit = np.broadcast_to(np.eye(n, dtype=complex), (K, n, n)).copy()
    lower, delta = certify_delta(stack, delta_unit)
    upper = sigma_max(Vinv @ stack @ V)
    return dict(
        upper=np.maximum(upper, lower),
        lower=lower,
        dl=Vinv,
        dr=Vinv,
        g=None,
        delta=delta,
        d_blocks=None,
        method="spectral_radius",
        _top=top,
    ), structure


def _sqrtm(D):
    w, U = scipy.linalg.eigh(0.5 * (D + D.conj().T))
    return (U * np.sqrt(np.maximum(w, 0.0))) @ U.conj().T


def _sqrtm_stack(D):
    return np.array([_sqrtm(Dk) for Dk in D])


def _finish(fields, single, structure=None):
    if isinstance(fields, tuple):
        fields, structure = fields
    fields = {k: v for k, v in fields.items() if not k.startswith("_")}
    fields.setdefault("fallback", np.zeros(np.shape(fields["upper"]), dtype=bool))
    # Both bounds are exact up to rounding; where they meet, rounding may put the lower one an
    # ulp above: raise the upper bound (the safe side) by that rounding.
    upper, lower = np.asarray(fields["upper"], float), np.asarray(fields["lower"], float)
    rounding = (lower > upper) & (lower <= upper * (1 + 1e-9))
    fields["upper"] = np.where(rounding, lower, upper)
    if single:
        fields = {k: (v[0] if isinstance(v, np.ndarray) else v) for k, v in fields.items()}
        fields["upper"] = float(fields["upper"])
        fields["lower"] = float(fields["lower"])
        fields["fallback"] = bool(fields["fallback"])
    return MuBounds(blocks=structure.rows, **fields)
