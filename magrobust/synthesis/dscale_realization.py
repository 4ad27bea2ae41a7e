"""State-space realization of a fitted D-scale ``gain · n(s)/d(s)``, accurate on its grid.

A biproper state space evaluates D(jω) as C (jωI − A)⁻¹B + D(∞).  Where |D(jω)| ≪ |D(∞)| that
sum cancels, and any realization stored in double precision loses ε |D(∞)| / |D(jω)|
relative there (perturbing C by ε relative moves the sum by ε |D(∞)|); near a lightly
damped root r every form, the factored one included, loses ε |r| / |jω − r|.  Structure can
add much more.  A cascade of unit-feedthrough sections loses ε / |g_k(jω)| in each section
k whose own gain is small, even where the product is not (a lead section and a lag section
active at the same frequency); which roots share a section, and the order of the sections,
decide how much.  A sum of first- and second-order terms (parallel form) avoids that but
cancels between large residues when poles are close.  The observer canonical form with
states scaled by the pole magnitudes evaluates numerator and denominator in one Horner-like
sweep and avoids both, but its eigenvalues, as an eigenvalue solver computes them, can miss
widely spread poles.  So several forms are built and measured on the grid against the
factored response, and the most accurate kept: forms with exact poles (cascade, parallel)
unless a merged (observer-form) block is clearly better and keeps the poles.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import control as ct
import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["Sections", "realization_error", "realize"]

_MAX_PAIRINGS = 256  # groupings of roots into cascade sections that are scored
_PAIRINGS_MEASURED = 6  # the best-scored ones are realized and measured
_MERGED_MAX_ORDER = 10  # largest order tried in observer form
_MERGED_PREFERENCE = 2.0  # a merged block must be this much more accurate to be used
_EIGENVALUE_RTOL = 1e-10  # of |Re p|: a merged block whose eigenvalues miss the poles is rejected


@dataclass(frozen=True)
class Sections:
    """Pole or zero set as second-order sections plus an optional first-order one.

    Frequencies are in units of the grid centre frequency.
    """

    pair_wn: np.ndarray  # natural frequencies of s² + 2ζω_n s + ω_n²
    pair_zeta: np.ndarray  # their damping ratios (> 1 for two real roots)
    single: np.ndarray  # ω_0 of s + ω_0, length 0 or 1

    def roots(self) -> np.ndarray:
        """Roots (negative real parts); real pairs computed without cancellation."""
        wn, zeta = self.pair_wn, self.pair_zeta
        disc = np.sqrt(zeta.astype(complex) ** 2 - 1.0)
        first = -wn * (zeta + disc)  # the larger root of a real pair
        second = np.where(zeta > 1.0, wn * wn / first, -wn * (zeta - disc))
        return np.concatenate([first, second, -self.single])


def _units(sec: Sections):
    """Complex pairs ``(ω_n, ζ)`` and real root frequencies (normalized), each sorted."""
    under = sec.pair_zeta <= 1.0
    wn, zeta = sec.pair_wn[~under], sec.pair_zeta[~under]
    fast = wn * (zeta + np.sqrt(zeta * zeta - 1.0))
    reals = np.concatenate([fast, wn * wn / fast, sec.single])
    pairs = sorted(zip(sec.pair_wn[under], sec.pair_zeta[under], strict=True))
    return [(float(w), float(z)) for w, z in pairs], sorted(float(r) for r in reals)


def _pairings(zeros: Sections, poles: Sections, limit):
    """Up to ``limit`` groupings of the roots into sections ``(b1, b0, poles)``.

    A section is ``(s + b1)/(s + p)`` (``b0`` None, poles ``("real", p)``) or
    ``(s² + b1 s + b0)/d(s)`` with poles ``("pair", ω_n, ζ)`` or ``("real", fast, slow)``: a
    pole pair takes a zero pair or two real zeros, a real pole a real zero, or a second real
    pole and a zero pair.  Roots are taken lowest first, so the first grouping matches
    neighbours.
    """
    zero_pairs, zero_reals = _units(zeros)
    pole_pairs, pole_reals = _units(poles)
    found = []

    def extend(prefix, zp, zr, pp, pr):
        if len(found) >= limit:
            return
        if not pp and not pr:
            found.append(prefix)
            return
        if pp and (not pr or pp[0][0] <= pr[0]):
            (wp, zeta), rest = pp[0], pp[1:]
            for i, (wz, zz) in enumerate(zp):
                section = (2.0 * zz * wz, wz * wz, ("pair", wp, zeta))
                extend([*prefix, section], zp[:i] + zp[i + 1 :], zr, rest, pr)
            for i, j in combinations(range(len(zr)), 2):
                others = [r for k, r in enumerate(zr) if k not in (i, j)]
                section = (zr[i] + zr[j], zr[i] * zr[j], ("pair", wp, zeta))
                extend([*prefix, section], zp, others, rest, pr)
            return
        p, rest = pr[0], pr[1:]
        for i, z in enumerate(zr):
            extend([*prefix, (z, None, ("real", p))], zp, zr[:i] + zr[i + 1 :], pp, rest)
        for j, q in enumerate(rest):
            for i, (wz, zz) in enumerate(zp):
                section = (2.0 * zz * wz, wz * wz, ("real", max(p, q), min(p, q)))
                extend([*prefix, section], zp[:i] + zp[i + 1 :], zr, pp, rest[:j] + rest[j + 1 :])

    extend([], zero_pairs, zero_reals, pole_pairs, pole_reals)
    return found


def _take_nearest(values, target, count):
    """Remove and return the ``count`` entries of ``values`` nearest to ``target`` in log."""
    chosen = sorted(range(len(values)), key=lambda i: abs(np.log(values[i] / target)))[:count]
    return [values.pop(i) for i in sorted(chosen, reverse=True)]


def _nearest_grouping(zeros: Sections, poles: Sections):
    """Sections pairing every pole unit with the zeros nearest in frequency (a heuristic
    that complements the scored groupings on high orders)."""
    zero_pairs, zero_reals = _units(zeros)
    pole_pairs, pole_reals = _units(poles)
    out = []
    for wp, zp in pole_pairs:
        near_pair = min(zero_pairs, key=lambda z: abs(np.log(z[0] / wp)), default=None)
        pair_distance = np.inf if near_pair is None else abs(np.log(near_pair[0] / wp))
        reals = sorted(zero_reals, key=lambda r: abs(np.log(r / wp)))[:2]
        real_distance = max((abs(np.log(r / wp)) for r in reals), default=np.inf)
        if len(reals) == 2 and real_distance < pair_distance:
            r1, r2 = _take_nearest(zero_reals, wp, 2)
            out.append((r1 + r2, r1 * r2, ("pair", wp, zp)))
        else:
            zero_pairs.remove(near_pair)
            out.append((2.0 * near_pair[1] * near_pair[0], near_pair[0] ** 2, ("pair", wp, zp)))
    for wz, zz in zero_pairs:
        r1, r2 = _take_nearest(pole_reals, wz, 2)
        out.append((2.0 * zz * wz, wz * wz, ("real", max(r1, r2), min(r1, r2))))
    for z, p in zip(zero_reals, pole_reals, strict=True):
        out.append((z, None, ("real", p)))
    return out


def _section_response(section, s):
    """Response of one monic section at normalized ``s = jω``."""
    b1, b0, poles = section
    if b0 is None:
        return (s + b1) / (s + poles[1])
    if poles[0] == "pair":
        den = s * s + 2.0 * poles[2] * poles[1] * s + poles[1] ** 2
    else:
        den = (s + poles[1]) * (s + poles[2])
    return (s * s + b1 * s + b0) / den


def _ordered_with_score(sections, s):
    """Sections ordered lowest static gain first, and a first-order bound of their error.

    A section's output ``y_k = y_{k−1} + c_k x_k`` cancels by ``|y_{k−1}/y_k| = 1/|g_k|``,
    and the cascade's output sums all increments, so partial products ``|y_k|`` above the
    final one cost too.  Gains below one first keep the partial products between ``|u|`` and
    ``|y|`` where the sections are lags or leads throughout.  The score is the worst ratio of
    that bound to the unavoidable ``max(1, 1/|y|)``.
    """
    ordered = sorted(sections, key=lambda section: abs(_section_response(section, 0j)))
    partial = np.cumprod(np.abs([_section_response(section, s) for section in ordered]), axis=0)
    final = partial[-1]
    previous = np.vstack([np.ones_like(final), partial[:-1]])
    bound = np.sum(np.maximum(1.0, previous / partial), axis=0) + np.sum(partial, axis=0) / final
    return ordered, float(np.max(bound / np.maximum(1.0, 1.0 / final)))


def _section_state_space(b1, b0, poles, w_c):
    """State space (rad/s) of one section with unit feedthrough."""
    if b0 is None:  # (s + z)/(s + p)
        z, p = b1 * w_c, poles[1] * w_c
        return np.array([[-p]]), np.array([[1.0]]), np.array([[z - p]])
    b1, b0 = b1 * w_c, b0 * w_c**2
    if poles[0] == "pair":
        # 1 + ((b1 - a1) s + (b0 - a0))/(s² + a1 s + a0), states scaled by ω_p.
        wp = poles[1] * w_c
        a0, a1 = wp * wp, 2.0 * poles[2] * wp
        a = np.array([[0.0, wp], [-wp, -a1]])
        return a, np.array([[0.0], [1.0]]), np.array([[(b0 - a0) / wp, b1 - a1]])
    # Two real poles: a triangular cascade keeps them exact however far apart they are.
    fast, slow = poles[1] * w_c, poles[2] * w_c
    c1 = b1 - (fast + slow)
    a = np.array([[-fast, 0.0], [fast, -slow]])  # second state scaled by `fast`
    return a, np.array([[1.0], [0.0]]), np.array([[c1, ((b0 - fast * slow) - c1 * slow) / fast]])


def _merged(sections):
    """Numerator and denominator (constant term first) and sorted pole magnitudes of the
    product of sections; every coefficient is a sum of positive terms, so it is exact to a
    few ε."""
    num, den, magnitudes = np.ones(1), np.ones(1), []
    for b1, b0, poles in sections:
        num = np.convolve(num, [b1, 1.0] if b0 is None else [b0, b1, 1.0])
        if poles[0] == "pair":
            wn, zeta = poles[1], poles[2]
            den = np.convolve(den, [wn * wn, 2.0 * zeta * wn, 1.0])
            magnitudes += [wn, wn]
        else:
            for p in poles[1:]:
                den = np.convolve(den, [p, 1.0])
                magnitudes.append(p)
    return num, den, np.sort(magnitudes)


def _observer_form(sections, w_c):
    """``(A, B, C)`` (rad/s) of the observer canonical form of a product of sections.

    With ``ξ_i = s^i x / σ_i`` (``x = u/d``) and ``σ_i`` the product of the ``i`` smallest
    pole magnitudes (Newton-polygon scaling), every entry is of the order of a pole
    magnitude; the form used is the transpose of that controllable form (same transfer
    function), whose evaluation runs like Horner's scheme.
    """
    num, den, magnitudes = _merged(sections)
    n = den.size - 1
    sigma = np.concatenate([[1.0], np.cumprod(magnitudes[:-1])])
    a = np.zeros((n, n))
    a[np.arange(n - 1), np.arange(1, n)] = magnitudes[:-1]
    a[n - 1, :] = -den[:n] * sigma / sigma[-1]
    c = (num[:n] - den[:n]) * sigma / sigma[-1]
    b_out = np.zeros((1, n))
    b_out[0, -1] = 1.0
    return a.T * w_c, c[:, None] * w_c, b_out


def _cascade(pieces, w_c):
    """``(A, B, C)`` (rad/s) of the series connection of unit-feedthrough pieces.

    A piece is one section (realized by :func:`_section_state_space`) or several merged into
    one block in observer form.
    """
    a_tot = np.zeros((0, 0))
    b_tot = np.zeros((0, 1))
    c_tot = np.zeros((1, 0))
    for piece in pieces:
        if len(piece) == 1:
            a, b, c = _section_state_space(*piece[0], w_c)
        else:
            a, b, c = _observer_form(piece, w_c)
        n0, n1 = a_tot.shape[0], a.shape[0]
        a_new = np.zeros((n0 + n1, n0 + n1))
        a_new[:n0, :n0] = a_tot
        a_new[n0:, :n0] = b @ c_tot
        a_new[n0:, n0:] = a
        a_tot, b_tot, c_tot = a_new, np.vstack([b_tot, b]), np.hstack([c_tot, c])
    return a_tot, b_tot, c_tot


def _parallel_form(zeros: Sections, poles: Sections, w_c):
    """``(A, B, C)`` (rad/s) of ``n(s)/d(s) − 1`` as a sum of first- and second-order terms.

    Poles stay exact (diagonal and rotation blocks); residues come from the factored
    response.  None when two poles coincide (no such form exists).
    """
    zero_roots, pole_roots = zeros.roots(), poles.roots()
    real = np.abs(pole_roots.imag) <= 0.0
    blocks, inputs, outputs = [], [], []
    with np.errstate(divide="ignore", invalid="ignore"):
        for i, p in enumerate(pole_roots):
            if p.imag < 0.0:
                continue
            others = np.delete(pole_roots, i)
            residue = np.prod(p - zero_roots) / np.prod(p - others)
            if not np.isfinite(residue):
                return None
            if real[i]:
                scale = np.sqrt(abs(residue.real))
                blocks.append([[p.real]])
                inputs.append([scale])
                outputs.append([np.sign(residue.real) * scale if scale else 0.0])
            else:
                # r/(s − p) + conj: with B = [β, 0], C = [2 Re r, 2 Im r]/β.
                scale = np.sqrt(2.0 * abs(residue))
                blocks.append([[p.real, p.imag], [-p.imag, p.real]])
                inputs.append([scale, 0.0])
                outputs.append([2.0 * residue.real / scale, 2.0 * residue.imag / scale])
    n = pole_roots.size
    a = np.zeros((n, n))
    k = 0
    for block in blocks:
        m = len(block)
        a[k : k + m, k : k + m] = block
        k += m
    b = np.concatenate(inputs)[:, None]
    c = np.concatenate(outputs)[None, :]
    return a * w_c, b * w_c, c


def _merged_pieces(sections):
    """The cascade of ``sections`` with each pair of neighbours merged in turn, then all."""
    for k in range(len(sections) - 1):
        yield [[s] for s in sections[:k]] + [sections[k : k + 2]] + [[s] for s in sections[k + 2 :]]
    if len(sections) > 2:
        yield [sections]


def _poles_kept(a, poles_rad_s):
    """Whether the eigenvalues of ``a`` are the intended poles to ``_EIGENVALUE_RTOL``."""
    eig = np.linalg.eigvals(a)
    cost = np.abs(eig[:, None] - poles_rad_s[None, :]) / np.abs(poles_rad_s.real)[None, :]
    rows, cols = linear_sum_assignment(cost)
    return bool(np.all(cost[rows, cols] <= _EIGENVALUE_RTOL))


def _grid_response(a, b, c, d, omega):
    """``C (jωI − A)⁻¹B + d`` of a SISO state space on the grid, by one batched solve."""
    n = a.shape[0]
    if n == 0:
        return np.full(len(omega), d, dtype=complex)
    shifted = 1j * np.asarray(omega)[:, None, None] * np.eye(n) - a
    states = np.linalg.solve(shifted, np.broadcast_to(b, (len(omega), n, 1)))
    return (c @ states)[:, 0, 0] + d


def _relative_error(abc, gain, omega, reference):
    """Worst ``|H(jω)/ref − 1|`` over the grid, in units of the unavoidable loss."""
    response = gain * _grid_response(*abc, 1.0, omega)
    unavoidable = np.maximum(1.0, gain / np.abs(reference))
    return float(np.max(np.abs(response / reference - 1.0) / unavoidable))


def realize(gain, zeros: Sections, poles: Sections, w_c, omega):
    """State space ``gain · n(s)/d(s)`` (rad/s), the most accurate found on the grid ``omega``.

    Candidates with exact poles: the cascades of the best-scored groupings of roots into
    sections and of the nearest-frequency grouping, and the parallel form.  Merged
    candidates: those cascades with neighbouring sections, or all of them, merged into one
    observer-form block; one is used only if it keeps the poles and beats the exact-pole
    forms by :data:`_MERGED_PREFERENCE`.
    """
    pole_roots = poles.roots()
    if pole_roots.size == 0:
        return ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[gain]], dt=0)
    s = 1j * omega / w_c
    reference = gain * np.prod((s[:, None] - zeros.roots()) / (s[:, None] - pole_roots), axis=1)
    scored = sorted(
        (_ordered_with_score(sections, s) for sections in _pairings(zeros, poles, _MAX_PAIRINGS)),
        key=lambda t: t[1],
    )
    nearest = _nearest_grouping(zeros, poles)
    groupings = [sections for sections, _ in scored[:_PAIRINGS_MEASURED]]
    groupings += [nearest, _ordered_with_score(nearest, s)[0]]
    exact = [_cascade([[section] for section in sections], w_c) for sections in groupings]
    parallel = _parallel_form(zeros, poles, w_c)
    exact += [] if parallel is None else [parallel]
    merged = []
    if pole_roots.size <= _MERGED_MAX_ORDER:
        merged = [
            _cascade(pieces, w_c) for sections in groupings for pieces in _merged_pieces(sections)
        ]

    def ranked(candidates):
        return sorted(
            ((_relative_error(abc, gain, omega, reference), i) for i, abc in enumerate(candidates))
        )

    exact_error, best = ranked(exact)[0]
    realization = exact[best]
    for error, i in ranked(merged):
        if error * _MERGED_PREFERENCE >= exact_error:
            break
        if _poles_kept(merged[i][0], pole_roots * w_c):
            realization = merged[i]
            break
    a, b, c = realization
    return ct.ss(a, b, gain * c, [[gain]], dt=0)


def realization_error(system, omega_rad_s, magnitude) -> float:
    """Worst ``| |D(jω)| / magnitude − 1 |`` of a SISO state space over the grid (rad/s)."""
    a, b, c, d = (np.asarray(m, dtype=float) for m in (system.A, system.B, system.C, system.D))
    response = _grid_response(a, b, c, d[0, 0], omega_rad_s)
    return float(np.max(np.abs(np.abs(response) / magnitude - 1.0)))
