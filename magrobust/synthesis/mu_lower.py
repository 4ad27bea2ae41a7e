"""Lower bounds of the structured singular value, each with the perturbation that proves it.

* :func:`complex_power_iteration` (vectorized over frequencies and starts): the power
  iteration of Packard & Doyle (1993, §9; Packard, Fan & Doyle 1988) for complex structures,

      β a = M b,   z_i = (‖w_i‖/‖a_i‖) a_i,   β w = M^H z,   b_i = (‖a_i‖/‖w_i‖) w_i

  for full blocks and z_i = (w_i^H a_i / |w_i^H a_i|) w_i, b_i = (a_i^H w_i / |a_i^H w_i|) a_i
  for repeated complex scalars.  From the iterate, Δ_i = w_i a_i^H / (‖w_i‖ ‖a_i‖) (or the
  phase δ_i I) has σ̄(Δ) = 1 and λ = the largest eigenvalue of M Δ gives μ ≥ |λ| with the
  certificate Δ / λ: det(I - M Δ/λ) = 0 and σ̄(Δ/λ) = 1/|λ|.  At a fixed point the block norms
  also give the D scaling d_i² = ‖w_i‖ / ‖a_i‖ that makes the upper bound equal (used as a
  start by the upper bound).
* :func:`mixed_local_search` (one frequency): for structures with real blocks, a local
  search over the real parameters (SLSQP) for the smallest structured Δ, real where the
  structure is real, with an eigenvalue of M Δ equal to 1, from several starts (the complex
  iteration's Δ, its real projection, and vertex directions).
"""

from __future__ import annotations

import numpy as np
import scipy.optimize

from magrobust.synthesis.blocks import FULL, REAL, BlockStructure


def _block_norms2(x, S):
    """Squared norm of each block of x (K, n) with indicator S (n, m)."""
    return (np.abs(x) ** 2) @ S


def complex_power_iteration(stack, structure: BlockStructure, b0, iterations=60):
    """Run the Packard-Doyle power iteration from the starts b0.

    Parameters
    ----------
    stack : ndarray, shape (K, n_z, n_w)
    b0 : ndarray, shape (K, n_w)
    iterations : int

    Returns
    -------
    a : ndarray (K, n_z)
        z-side vector (proportional to the eigenvector of M Δ).
    w : ndarray (K, n_w)
        w-side vector.
    """
    m = len(structure.blocks)
    zidx, widx = structure.z_block_index(), structure.w_block_index()
    Sz, Sw = np.eye(m)[zidx], np.eye(m)[widx]
    full = np.array([b.kind == FULL for b in structure.blocks])
    scal_z = ~full[zidx]
    scal_w = ~full[widx]
    scalar_any = bool(np.any(~full))
    # For scalar blocks (square) the z- and w-coordinates correspond one to one.
    z_to_w = np.zeros(structure.n_z, dtype=int)
    w_to_z = np.zeros(structure.n_w, dtype=int)
    for blk in structure.blocks:
        if blk.kind != FULL:
            z_to_w[blk.z_slice] = np.arange(blk.w_slice.start, blk.w_slice.stop)
            w_to_z[blk.w_slice] = np.arange(blk.z_slice.start, blk.z_slice.stop)
    Mh = stack.conj().transpose(0, 2, 1)
    b = b0 / np.linalg.norm(b0, axis=1, keepdims=True)
    a = np.einsum("kij,kj->ki", stack, b)
    w = np.einsum("kij,kj->ki", Mh, a)
    tiny = 1e-300
    for it in range(iterations):
        a = np.einsum("kij,kj->ki", stack, b)
        na2 = (a.real**2 + a.imag**2) @ Sz
        nw2 = (w.real**2 + w.imag**2) @ Sw
        z = a * np.sqrt(nw2 / np.maximum(na2, tiny))[:, zidx]
        if scalar_any:
            wz = w[:, z_to_w]
            ph = _phase((wz.conj() * a) @ Sz)  # phase(w_i^H a_i)
            z = np.where(scal_z, ph[:, zidx] * wz, z)
        w = np.einsum("kij,kj->ki", Mh, z)
        nw2 = (w.real**2 + w.imag**2) @ Sw
        b = w * np.sqrt(na2 / np.maximum(nw2, tiny))[:, widx]
        if scalar_any:
            aw = a[:, w_to_z]
            ph = _phase((aw.conj() * w) @ Sw)  # phase(a_i^H w_i)
            b = np.where(scal_w, ph[:, widx] * aw, b)
        if it % 8 == 7:  # the iteration is scale-free; rescale now and then against overflow
            nb = np.sqrt(np.sum(b.real**2 + b.imag**2, axis=1, keepdims=True))
            b /= np.maximum(nb, tiny)
            w /= np.maximum(np.sqrt(np.sum(w.real**2 + w.imag**2, axis=1, keepdims=True)), tiny)
    return a, w


def _phase(s):
    mag = np.abs(s)
    return np.where(mag > 1e-300, s / np.maximum(mag, 1e-300), 1.0)


def delta_from_vectors(structure: BlockStructure, a, w):
    """Unit-norm structured Δ (K, n_w, n_z) aligned with the power-iteration vectors."""
    K = a.shape[0]
    delta = np.zeros((K, structure.n_w, structure.n_z), dtype=complex)
    for blk in structure.blocks:
        ai, wi = a[:, blk.z_slice], w[:, blk.w_slice]
        if blk.kind == FULL:
            na = np.linalg.norm(ai, axis=1)
            nw = np.linalg.norm(wi, axis=1)
            ok = (na > 1e-300) & (nw > 1e-300)
            Di = wi[:, :, None] * ai.conj()[:, None, :]
            Di[ok] /= (na * nw)[ok, None, None]
            Di[~ok] = 0.0
            Di[~ok, 0, 0] = 1.0
        else:
            s = np.sum(ai.conj() * wi, axis=1)
            ph = np.where(np.abs(s) > 1e-300, s / np.maximum(np.abs(s), 1e-300), 1.0)
            if blk.kind == REAL:
                ph = np.where(ph.real >= 0, 1.0, -1.0)
            Di = ph[:, None, None] * np.eye(blk.rows)
        delta[:, blk.w_slice, blk.z_slice] = Di
    return delta


def certify_delta(stack, delta_unit, real_only=False):
    """μ lower bound |λ| from the largest (real, if real_only) eigenvalue λ of M Δ.

    Returns (lower (K,), delta (K, n_w, n_z)) with delta = Δ/λ (zero where lower is 0), so
    that det(I - M delta) = 0 up to rounding and σ̄(delta) = σ̄(Δ)/|λ|.
    """
    lam = np.linalg.eigvals(np.einsum("kij,kjl->kil", stack, delta_unit))
    if real_only:
        is_real = np.abs(lam.imag) <= 1e-10 * np.maximum(np.abs(lam), 1e-300)
        lam = np.where(is_real, lam.real, 0.0)
    k = np.argmax(np.abs(lam), axis=1)
    top = lam[np.arange(lam.shape[0]), k]
    if real_only:
        top = top.real
    lower = np.abs(top)
    ok = lower > 0
    # complex unless both are real: a real Δ direction over a complex λ stays complex
    delta = np.zeros(delta_unit.shape, dtype=np.result_type(delta_unit, top))
    delta[ok] = delta_unit[ok] / top[ok, None, None]
    return lower, delta


# ---------------------------------------------------------------- real / mixed structures


class _MixedParam:
    """Δ(p) for a mixed structure: real δ_i I, complex δ_i I and full δ_i u_i v_i^H."""

    def __init__(self, structure: BlockStructure, delta_unit):
        self.structure = structure
        self.parts = []  # (block, is_real, basis matrix in Δ coordinates)
        for blk in structure.blocks:
            E = np.zeros((structure.n_w, structure.n_z), dtype=complex)
            if blk.kind == FULL:
                Di = delta_unit[blk.w_slice, blk.z_slice]
                nrm = np.linalg.norm(Di, 2)
                E[blk.w_slice, blk.z_slice] = Di / nrm if nrm > 0 else 0.0
            else:
                E[blk.w_slice, blk.z_slice] = np.eye(blk.rows)
            self.parts.append((blk.kind == REAL, E))
        self.n_real = sum(1 for r, _ in self.parts if r)
        self.n_par = sum(1 if r else 2 for r, _ in self.parts)

    def coefficients(self, p):
        out, j = [], 0
        for is_real, _ in self.parts:
            if is_real:
                out.append(complex(p[j]))
                j += 1
            else:
                out.append(complex(p[j], p[j + 1]))
                j += 2
        return np.array(out)

    def delta(self, p):
        c = self.coefficients(p)
        return sum(ci * E for ci, (_, E) in zip(c, self.parts, strict=True))


def screened_starts(M, structure: BlockStructure, delta_unit, rng, floor=0.0, samples=256, keep=3):
    """Structured starts Δ0 for :func:`mixed_local_search` with a real eigenvalue 1 of M Δ0.

    With complex M and real blocks, the destabilizing Δ are isolated points that a local
    search finds only from nearby.  Δ(p) is sampled on the boundary of the unit box (real
    coefficients uniform in [−1, 1], complex ones of modulus 1 with a uniform phase, full
    blocks along ``delta_unit``'s rank-one directions); each sample is scored by the largest
    |λ| among the eigenvalues of M Δ(p) within 5 % of the real axis (Δ(p)/Re λ then nearly
    destabilizes with size ≤ 1/|Re λ|), and the ``keep`` best whose |Re λ| exceeds ``floor``
    (the lower bound already found) are returned scaled by 1/Re λ (a real factor, so real
    blocks stay real).

    Parameters
    ----------
    M : ndarray, shape (n_z, n_w)
    delta_unit : ndarray, shape (n_w, n_z)
        Structured perturbation whose full blocks give the rank-one directions.
    rng : numpy.random.Generator
    """
    par = _MixedParam(structure, delta_unit)
    basis = np.array([E for _, E in par.parts])  # (m, n_w, n_z)
    columns = []
    for is_real, _ in par.parts:
        if is_real:
            columns.append(rng.uniform(-1.0, 1.0, samples) + 0j)
        else:
            columns.append(np.exp(2j * np.pi * rng.uniform(0.0, 1.0, samples)))
    coefficients = np.column_stack(columns)  # (samples, m)
    deltas = np.einsum("si,iwz->swz", coefficients, basis)
    lam = np.linalg.eigvals(M[None] @ deltas)
    near_real = np.abs(lam.imag) <= 0.05 * np.abs(lam)
    score = np.where(near_real, np.abs(lam), 0.0)
    best_eig = np.argmax(score, axis=1)
    best = score[np.arange(samples), best_eig]
    order = np.argsort(-best)[:keep]
    top = lam[order, best_eig[order]].real
    # A sample with no eigenvalue near the real axis (score 0) is no start.
    return [
        deltas[s] / t for s, t in zip(order, top, strict=True) if best[s] > 0 and abs(t) > floor
    ]


def mixed_local_search(M, structure: BlockStructure, starts, max_starts=6):
    """Smallest structured Δ found with det(I - M Δ) = 0, real on the real blocks.

    Parameters
    ----------
    M : ndarray, shape (n_z, n_w)
    starts : list of ndarray
        Structured start perturbations Δ0 (n_w, n_z); their full blocks fix the rank-one
        directions searched.

    Returns
    -------
    lower : float
        1/σ̄(Δ) of the best Δ found (0 when none).
    delta : ndarray (n_w, n_z)
    """
    best = (0.0, np.zeros((structure.n_w, structure.n_z), dtype=complex))
    has_full = any(b.kind == FULL for b in structure.blocks)
    for delta0 in starts[:max_starts]:
        for _round in range(3 if has_full else 1):
            found = _search_from(M, structure, delta0)
            if found is None:
                break
            lower, delta = found
            improved = lower > best[0] * (1 + 1e-9)
            if improved:
                best = (lower, delta)
            if not (has_full and improved):
                break
            # Re-align the full blocks' rank-one directions with the null vectors of I - M Δ
            # (the Packard-Doyle fixed-point condition) and search again from there.
            delta0 = _realign_full_blocks(M, structure, delta)
    return best


def _search_from(M, structure, delta0):
    par = _MixedParam(structure, delta0)
    res = _solve_one(M, par, _initial_params(par, delta0))
    if res is None:
        return None
    delta = par.delta(res)
    lam = np.linalg.eigvals(M @ delta)
    lam_real = lam[np.abs(lam.imag) <= 1e-9 * max(1.0, np.max(np.abs(lam)))].real
    if lam_real.size == 0:
        return None
    top = lam_real[np.argmax(np.abs(lam_real))]
    if abs(top) < 1e-12:
        return None
    delta = delta / top  # exact real scaling keeps the real blocks real
    nrm = np.linalg.norm(delta, 2)
    return (1.0 / nrm, delta) if nrm > 0 else None


def _realign_full_blocks(M, structure, delta):
    n = M.shape[0]
    _, _, vh = np.linalg.svd(np.eye(n) - M @ delta)
    x = vh[-1].conj()  # right null vector (z coordinates)
    _, _, vh2 = np.linalg.svd((np.eye(n) - M @ delta).conj().T)
    y = vh2[-1].conj()  # left null vector: y^H (I - M Δ) = 0
    wt = M.conj().T @ y
    out = delta.copy()
    for blk in structure.blocks:
        if blk.kind != FULL:
            continue
        xi, wi = x[blk.z_slice], wt[blk.w_slice]
        if np.linalg.norm(xi) < 1e-14 or np.linalg.norm(wi) < 1e-14:
            continue
        E = np.outer(wi, xi.conj()) / (np.linalg.norm(wi) * np.linalg.norm(xi))
        Di = delta[blk.w_slice, blk.z_slice]
        out[blk.w_slice, blk.z_slice] = np.vdot(E, Di) * E  # keep the block's size and phase
    return out


def _initial_params(par: _MixedParam, delta0):
    p = []
    for is_real, E in par.parts:
        mask = np.abs(E) > 0
        ratio = delta0[mask] / E[mask]
        c = ratio.flat[0] if ratio.size else 0.0
        if is_real:
            p.append(float(np.real(c)))
        else:
            p += [float(np.real(c)), float(np.imag(c))]
    return np.array(p)


def _solve_one(M, par: _MixedParam, p0):
    """SLSQP: minimize t subject to |δ_i| <= t and an eigenvalue of M Δ(p) equal to 1."""
    n = par.n_par
    ME = [M @ E for _, E in par.parts]
    real_flags = [r for r, _ in par.parts]

    cache = {}

    def eig_near_one(p):
        key = p.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = _eig_near_one(p)
        return cache[key]

    def _eig_near_one(p):
        A = sum(ci * X for ci, X in zip(par.coefficients(p), ME, strict=True))
        lam, V = np.linalg.eig(A)
        k = np.argmin(np.abs(lam - 1.0))
        try:
            y = np.linalg.solve(V.conj().T, np.eye(A.shape[0])[:, k])  # left eigenvector
        except np.linalg.LinAlgError:
            y = V[:, k]
        return lam[k], V[:, k], y

    def eq(q):
        lam, _, _ = eig_near_one(q[:n])
        return np.array([lam.real - 1.0, lam.imag])

    def eq_jac(q):
        _, x, y = eig_near_one(q[:n])
        den = np.vdot(y, x)
        if abs(den) < 1e-14:
            den = 1e-14
        cols, j = [], 0
        for is_real, X in zip(real_flags, ME, strict=True):
            dl = np.vdot(y, X @ x) / den
            cols.append(dl)
            if not is_real:
                cols.append(1j * dl)
            j += 1
        J = np.array(cols)
        return np.vstack([np.r_[J.real, 0.0], np.r_[J.imag, 0.0]])

    cons_ineq = []
    j = 0
    for is_real in real_flags:
        if is_real:
            cons_ineq.append((j, True))
            j += 1
        else:
            cons_ineq.append((j, False))
            j += 2

    def ineq(q):
        t = q[n]
        out = []
        for idx, is_real in cons_ineq:
            if is_real:
                out += [t - q[idx], t + q[idx]]
            else:
                out.append(t**2 - q[idx] ** 2 - q[idx + 1] ** 2)
        return np.array(out)

    def ineq_jac(q):
        t = q[n]
        rows = []
        for idx, is_real in cons_ineq:
            if is_real:
                r1 = np.zeros(n + 1)
                r1[idx], r1[n] = -1.0, 1.0
                r2 = np.zeros(n + 1)
                r2[idx], r2[n] = 1.0, 1.0
                rows += [r1, r2]
            else:
                r = np.zeros(n + 1)
                r[idx], r[idx + 1], r[n] = -2 * q[idx], -2 * q[idx + 1], 2 * t
                rows.append(r)
        return np.array(rows)

    t0 = float(np.max(np.abs(par.coefficients(p0)))) if p0.size else 1.0
    q0 = np.r_[p0, t0]
    obj = np.zeros(n + 1)
    obj[n] = 1.0
    with np.errstate(all="ignore"):
        res = scipy.optimize.minimize(
            lambda q: q[n],
            q0,
            jac=lambda q: obj,
            method="SLSQP",
            constraints=[
                {"type": "eq", "fun": eq, "jac": eq_jac},
                {"type": "ineq", "fun": ineq, "jac": ineq_jac},
            ],
            options={"maxiter": 60, "ftol": 1e-10},
        )
    if not np.all(np.isfinite(res.x)) or np.max(np.abs(eq(res.x))) > 1e-8:
        return None
    return res.x[:n]
