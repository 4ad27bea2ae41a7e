"""Upper bounds of the structured singular value.

The per-block scalar-D engine:

* :func:`bfgs_log_d` on :class:`ScaledSigma` (vectorized over frequency, numpy only): minimizes
  σ̄(D_z M D_w⁻¹) over per-block scalar scalings D = diag(d_i I).  σ̄(e^X M e^-X) is
  convex in the diagonal X (Sezginer & Overton 1990), so the minimization is global: Osborne
  balancing of the block Frobenius norms gives the start, then BFGS on log d with an Armijo line
  search refines it (BFGS copes with the non-smooth minimum where σ̄ is repeated, Lewis &
  Overton 2013).  σ̄ and its singular vectors come from a warm-started two-vector subspace
  iteration (a two-fold σ̄ is resolved exactly by the 2×2 Rayleigh-Ritz step); the returned
  bound is recomputed by LAPACK at the final D, so it is a certified bound whatever the
  optimizer's accuracy.  For a full complex block or a 1×1 complex scalar this D is the exact
  commuting set; for repeated scalars and real blocks it is a valid but more conservative one.

The D-G LMI bound for mixed real/complex structures is in :mod:`magrobust.synthesis.mu_lmi`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.synthesis.blocks import BlockStructure, as_matrix_stack, parse_blocks
from magrobust.synthesis.mu_lower import (
    certify_delta,
    complex_power_iteration,
    delta_from_vectors,
)

X_LIMIT = 25.0  # |log d| cap: reducible M drives some d to 0 or infinity


def _batched_matvec(A, V):
    return np.einsum("kij,kjl->kil", A, V)


def _orthonormalize2(V):
    """Gram-Schmidt on the two columns of each V[k] (shape (K, n, 2)), in place."""
    v1, v2 = V[:, :, 0], V[:, :, 1]
    n1 = np.sqrt(np.sum(v1.real**2 + v1.imag**2, axis=1, keepdims=True))
    zero = n1[:, 0] == 0.0
    if np.any(zero):  # A annihilates the first direction (A = 0, or a null vector): any other
        v1[zero] = np.exp(0.7j * np.arange(v1.shape[1]))[None, :]
        n1[zero] = np.sqrt(v1.shape[1])
    v1 /= n1
    v2 -= v1 * np.sum(v1.conj() * v2, axis=1, keepdims=True)
    n2 = np.sqrt(np.sum(v2.real**2 + v2.imag**2, axis=1, keepdims=True))
    tiny = n2[:, 0] < 1e-12
    if np.any(tiny):  # rank-one A annihilates the second direction: take any orthogonal one
        e = np.exp(1.3j * np.arange(v1.shape[1]))[None, :] * np.ones((int(tiny.sum()), 1))
        for _ in range(2):
            e = e - v1[tiny] * np.sum(v1[tiny].conj() * e, axis=1, keepdims=True)
        v2[tiny] = e
        n2[tiny] = np.linalg.norm(e, axis=1, keepdims=True)
    v2 /= n2
    return V


def top_singular_triplet(A, V, iterations):
    """σ̄ and singular vectors of each A[k] by subspace iteration on span(V[k]).

    Parameters
    ----------
    A : ndarray, shape (K, p, q)
    V : ndarray, shape (K, q, 2)
        Warm start (two columns, any full-rank pair).
    iterations : int

    Returns
    -------
    sigma (K,), u (K, p), v (K, q), V (K, q, 2) for the next warm start.
    """
    if A.shape[2] == 1:  # one column: σ̄ = its norm, v = 1
        sigma = np.linalg.norm(A[:, :, 0], axis=1)
        v = np.ones((A.shape[0], 1), dtype=complex)
        u = A[:, :, 0] / np.maximum(sigma, 1e-300)[:, None]
        return sigma, u, v, V
    Ah = A.conj().transpose(0, 2, 1)
    V = _orthonormalize2(np.array(V, dtype=complex))
    for _ in range(iterations):
        V = _orthonormalize2(_batched_matvec(Ah, _batched_matvec(A, V)))
    W = _batched_matvec(A, V)
    a = np.sum(np.abs(W[:, :, 0]) ** 2, axis=1)
    c = np.sum(np.abs(W[:, :, 1]) ** 2, axis=1)
    b = np.sum(W[:, :, 0].conj() * W[:, :, 1], axis=1)
    half = 0.5 * (a - c)
    root = np.sqrt(half**2 + np.abs(b) ** 2)
    lam = 0.5 * (a + c) + root
    # Top eigenvector of [[a, b], [b*, c]]: (b, lam - a), or (1, 0) when b = 0 and a >= c.
    e1 = np.where(np.abs(b) > 1e-300, b, np.where(a >= c, 1.0, 0.0))
    e2 = np.where(np.abs(b) > 1e-300, lam - a, np.where(a >= c, 0.0, 1.0))
    ne = np.sqrt(np.abs(e1) ** 2 + np.abs(e2) ** 2)
    e1, e2 = e1 / ne, e2 / ne
    v = V[:, :, 0] * e1[:, None] + V[:, :, 1] * e2[:, None]
    sigma = np.sqrt(np.maximum(lam, 0.0))
    u = (W[:, :, 0] * e1[:, None] + W[:, :, 1] * e2[:, None]) / np.maximum(sigma, 1e-300)[:, None]
    return sigma, u, v, V


def sigma_max(A):
    """Largest singular value of each A[k] by LAPACK (used to certify bounds)."""
    if A.shape[1] <= A.shape[2]:
        G = A @ A.conj().transpose(0, 2, 1)
    else:
        G = A.conj().transpose(0, 2, 1) @ A
    return np.sqrt(np.maximum(np.linalg.eigvalsh(G)[:, -1], 0.0))


class ScaledSigma:
    """σ̄(D_z M D_w⁻¹) and its gradient in x = log d for a frequency stack."""

    def __init__(self, stack, structure: BlockStructure):
        self.M = stack
        self.zidx = structure.z_block_index()
        self.widx = structure.w_block_index()
        m = len(structure.blocks)
        self.Sz = np.eye(m)[self.zidx]  # (n_z, m) indicator of each row's block
        self.Sw = np.eye(m)[self.widx]

    def scaled(self, x, k):
        return self.M[k] * np.exp(x[:, self.zidx][:, :, None] - x[:, self.widx][:, None, :])

    def __call__(self, x, k, V, iterations):
        sigma, u, v, V = top_singular_triplet(self.scaled(x, k), V, iterations)
        grad = sigma[:, None] * ((np.abs(u) ** 2) @ self.Sz - (np.abs(v) ** 2) @ self.Sw)
        return sigma, grad, V


def osborne_start(stack, structure: BlockStructure, sweeps=8, tol=0.0):
    """log d from Osborne balancing of the block Frobenius norms (minimizes ‖D M D⁻¹‖_F).

    Parameters
    ----------
    stack : ndarray, shape (K, n_z, n_w)
    structure : BlockStructure
    sweeps : int
        Most coordinate sweeps (each minimizes exactly over one block's log d at a time).
    tol : float
        Stop when no log d moved by more than ``tol`` in a sweep (0: run every sweep).

    Returns
    -------
    ndarray, shape (K, m)
        log d, the last block's 0, clipped to ±X_LIMIT (a reducible M has no minimizer).
    """
    m = len(structure.blocks)
    Sz = np.eye(m)[structure.z_block_index()]
    Sw = np.eye(m)[structure.w_block_index()]
    # Work on |M| / max|M| so that the squares neither overflow nor underflow.
    peak = np.max(np.abs(stack), axis=(1, 2), keepdims=True)
    magnitude = np.abs(stack) / np.where(peak > 0, peak, 1.0)
    N = np.einsum("zi,kzw,wj->kij", Sz, magnitude**2, Sw)
    N[:, np.arange(m), np.arange(m)] = 0.0
    x = np.zeros((stack.shape[0], m))
    for _ in range(sweeps):
        before = x.copy()
        for i in range(m):
            r = np.sum(N[:, i, :] * np.exp(2.0 * (x[:, [i]] - x)), axis=1)
            c = np.sum(N[:, :, i] * np.exp(2.0 * (x - x[:, [i]])), axis=1)
            ok = (r > 0) & (c > 0)
            x[ok, i] += 0.25 * np.log(c[ok] / r[ok])
        x = np.clip(x - x[:, [-1]], -X_LIMIT, X_LIMIT)
        if tol > 0 and np.max(np.abs(x - before), initial=0.0) <= tol:
            break
    return x


def bfgs_log_d(fun, x, maxit=60, rtol=1e-7):
    """Vectorized BFGS with Armijo backtracking on the first m-1 log-scalings."""
    K, m = x.shape
    n = m - 1
    V = np.ones((K, fun.M.shape[2], 2), dtype=complex)
    V[:, :, 1] = np.exp(1j * np.arange(fun.M.shape[2]))
    f, g, V = fun(x, np.arange(K), V, 25)
    if n == 0:
        return x, f
    g = g[:, :n]
    f0 = f.copy()
    Hinv = np.broadcast_to(np.eye(n), (K, n, n)).copy() / np.maximum(f0, 1e-300)[:, None, None]
    active = np.ones(K, dtype=bool)
    stalls = np.zeros(K, dtype=int)
    for _ in range(maxit):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        gk = g[idx]
        p = -np.einsum("kij,kj->ki", Hinv[idx], gk)
        slope = np.sum(gk * p, axis=1)
        reset = slope >= -1e-300
        if np.any(reset):
            Hinv[idx[reset]] = np.eye(n) / np.maximum(f0[idx[reset]], 1e-300)[:, None, None]
            p[reset] = -gk[reset] / np.maximum(f0[idx[reset]], 1e-300)[:, None]
            slope[reset] = np.sum(gk[reset] * p[reset], axis=1)
        t = np.ones(idx.size)
        x_new = x[idx].copy()
        f_new = np.empty(idx.size)
        g_new = np.empty((idx.size, n))
        V_new = V[idx].copy()
        todo = np.arange(idx.size)
        for _ls in range(30):
            xt = x[idx[todo]].copy()
            xt[:, :n] = np.clip(xt[:, :n] + t[todo, None] * p[todo], -X_LIMIT, X_LIMIT)
            ft, gt, Vt = fun(xt, idx[todo], V[idx[todo]], 6)
            ok = ft <= f[idx[todo]] + 1e-4 * t[todo] * slope[todo]
            done = todo[ok]
            x_new[done], f_new[done], g_new[done], V_new[done] = (
                xt[ok],
                ft[ok],
                gt[ok, :n],
                Vt[ok],
            )
            todo = todo[~ok]
            if todo.size == 0:
                break
            t[todo] *= 0.5
        failed = np.zeros(idx.size, dtype=bool)
        failed[todo] = True
        acc = ~failed
        ia = idx[acc]
        s = x_new[acc, :n] - x[ia, :n]
        y = g_new[acc] - g[ia]
        sy = np.sum(s * y, axis=1)
        decrease = f[ia] - f_new[acc]
        x[ia], f[ia], g[ia], V[ia] = x_new[acc], f_new[acc], g_new[acc], V_new[acc]
        upd = sy > 1e-14 * np.maximum(f0[ia], 1e-300)
        if np.any(upd):
            iu = ia[upd]
            su, yu, rho = s[upd], y[upd], 1.0 / sy[upd]
            Hy = np.einsum("kij,kj->ki", Hinv[iu], yu)
            yHy = np.sum(yu * Hy, axis=1)
            Hinv[iu] += ((1.0 + rho * yHy) * rho)[:, None, None] * su[:, :, None] * su[
                :, None, :
            ] - rho[:, None, None] * (
                Hy[:, :, None] * su[:, None, :] + su[:, :, None] * Hy[:, None, :]
            )
        small = decrease <= rtol * f[ia]
        stalls[ia] = np.where(small, stalls[ia] + 1, 0)
        active[idx[failed]] = False
        active[ia[stalls[ia] >= 3]] = False
    return x, f


@dataclass(frozen=True)
class ScalarDScaleResult:
    """μ bounds from per-block scalar D scalings (see :func:`scalar_dscale_upper`).

    Attributes
    ----------
    upper : ndarray, shape (K,)
        σ̄(D_z M D_w⁻¹) at the returned scalings, computed by LAPACK: a certified μ upper bound.
    d_blocks : ndarray, shape (K, m)
        d_i of each block, normalized so that the last block's d is 1; D_z = diag(d_i I_Ci)
        scales the rows of M and D_w = diag(d_i I_Ri) its columns.
    lower : ndarray, shape (K,)
        Certified lower bound of complex μ from the power iteration run alongside (nan when
        the structure has real blocks, for which it would bound complex μ only).
    """

    upper: np.ndarray
    d_blocks: np.ndarray
    lower: np.ndarray


def scalar_dscale_upper(M, blocks, d0=None, tol=1e-4) -> ScalarDScaleResult:
    """μ upper bound min over D = diag(d_i I) of σ̄(D_z M D_w⁻¹), vectorized over frequency.

    This is the bound D-K iteration fits: one positive scalar per block.  It is the exact
    complex upper bound for full complex blocks and 1×1 complex scalars; for repeated scalar
    blocks and real blocks it is a valid but more conservative upper bound than
    :func:`magrobust.synthesis.mu.mussv`.

    Parameters
    ----------
    M : array_like, complex, shape (n_z, n_w) or (K, n_z, n_w)
        One matrix or a frequency stack; n_z = ΣC rows, n_w = ΣR columns (MATLAB convention).
    blocks : array_like of int, shape (m, 2)
        MATLAB ``mussv`` block structure.
    d0 : array_like, shape (m,) or (K, m), optional
        Positive warm-start scalings (for instance the previous D-K iteration's); the best of
        this start, Osborne balancing and the power-iteration scaling is refined.
    tol : float
        Relative accuracy aimed at (stop when the gap to the lower bound is below it).

    Returns
    -------
    ScalarDScaleResult
        Always with a leading frequency axis (K = 1 for one matrix).
    """
    structure = parse_blocks(blocks)
    stack, _ = as_matrix_stack(M, structure)
    res = complex_dscale_bounds(stack, structure, tol=tol, d0=d0)
    lower = res.lower if not structure.has_real else np.full(stack.shape[0], np.nan)
    return ScalarDScaleResult(upper=res.upper, d_blocks=np.exp(res.log_d), lower=lower)


@dataclass(frozen=True)
class ComplexBounds:
    """Internal result of :func:`complex_dscale_bounds` (leading axis K)."""

    upper: np.ndarray
    log_d: np.ndarray
    lower: np.ndarray
    delta: np.ndarray


def _start_vectors(fun, x, rng, n_random):
    """Power-iteration starts: D_w⁻¹ v from the scaled top singular vector, plus random ones."""
    K = x.shape[0]
    n_w = fun.M.shape[2]
    V = np.ones((K, n_w, 2), dtype=complex)
    V[:, :, 1] = np.exp(1j * np.arange(n_w))
    _, _, v, _ = top_singular_triplet(fun.scaled(x, np.arange(K)), V, 4)
    starts = [v * np.exp(-x[:, fun.widx])]
    for _ in range(n_random):
        starts.append(rng.standard_normal((K, n_w)) + 1j * rng.standard_normal((K, n_w)))
    return starts


def power_bounds(stack, structure, starts, iterations):
    """Best certified power-iteration lower bound over the starts, and its D scaling."""
    K = stack.shape[0]
    S = len(starts)
    a, w = complex_power_iteration(
        np.concatenate([stack] * S), structure, np.concatenate(starts), iterations
    )
    zidx, widx = structure.z_block_index(), structure.w_block_index()
    m = len(structure.blocks)
    Sz, Sw = np.eye(m)[zidx], np.eye(m)[widx]
    # Pick the start whose Δ gives the largest |a^H M Δ a| / |a|^2 (cheap), certify only it.
    delta_all = delta_from_vectors(structure, a, w)
    Ma = np.einsum("kij,kjl,kl->ki", np.concatenate([stack] * S), delta_all, a)
    est = np.abs(np.sum(a.conj() * Ma, axis=1)) / np.maximum(np.sum(np.abs(a) ** 2, axis=1), 1e-300)
    pick = np.argmax(est.reshape(S, K), axis=0) * K + np.arange(K)
    lower, delta = certify_delta(stack, delta_all[pick])
    na2 = (np.abs(a[pick]) ** 2) @ Sz
    nw2 = (np.abs(w[pick]) ** 2) @ Sw
    with np.errstate(divide="ignore", invalid="ignore"):
        x = 0.25 * np.log(nw2 / na2)  # d_i² = ‖w_i‖/‖a_i‖ at a fixed point
    x = np.where(np.isfinite(x), x, 0.0)
    x = np.clip(x - x[:, [-1]], -X_LIMIT, X_LIMIT)
    return lower, delta, x


def complex_dscale_bounds(stack, structure: BlockStructure, tol=1e-4, d0=None, seed=0):
    """Upper (scalar D) and lower (power iteration) bounds treating every block as complex."""
    K = stack.shape[0]
    m = len(structure.blocks)
    fun = ScaledSigma(stack, structure)
    k_all = np.arange(K)
    rng = np.random.default_rng(seed)
    x = osborne_start(stack, structure)
    candidates = [x]
    if d0 is not None:
        d0 = np.broadcast_to(np.asarray(d0, dtype=float), (K, m))
        if not np.all(np.isfinite(d0)) or np.any(d0 <= 0):
            raise InvalidInputError("d0 must contain finite positive scalings.")
        candidates.append(np.clip(np.log(d0) - np.log(d0[:, [-1]]), -X_LIMIT, X_LIMIT))
    lower, delta, x = power_bounds(stack, structure, _start_vectors(fun, candidates[0], rng, 2), 40)
    upper = sigma_max(fun.scaled(x, k_all))
    # Where the power iteration's D leaves a gap, try the other starts (certified values).
    idx = np.flatnonzero(upper > lower * (1.0 + tol))
    for c in candidates:
        if idx.size == 0:
            break
        val = sigma_max(fun.scaled(c[idx], idx))
        better = val < upper[idx]
        x[idx[better]], upper[idx[better]] = c[idx[better]], val[better]
    gap = upper > lower * (1.0 + tol)
    if m > 1 and np.any(gap):
        idx = np.flatnonzero(gap)
        sub = ScaledSigma(stack[idx], structure)
        x_ref, _ = bfgs_log_d(sub, x[idx].copy(), rtol=0.01 * tol)
        up_ref = sigma_max(sub.scaled(x_ref, np.arange(idx.size)))
        better = up_ref < upper[idx]
        x[idx[better]], upper[idx[better]] = x_ref[better], up_ref[better]
        # Packard-Doyle: restart the power iteration from the refined upper bound's vectors.
        gap_idx = idx[upper[idx] > lower[idx] * (1.0 + tol)]
        if gap_idx.size:
            sub = ScaledSigma(stack[gap_idx], structure)
            starts = _start_vectors(sub, x[gap_idx], rng, 3)
            lo2, de2, _ = power_bounds(stack[gap_idx], structure, starts, 80)
            better = lo2 > lower[gap_idx]
            lower[gap_idx[better]], delta[gap_idx[better]] = lo2[better], de2[better]
    return ComplexBounds(upper=upper, log_d=x, lower=lower, delta=delta)
