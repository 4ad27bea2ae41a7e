"""Substitution of values for uncertain elements (``usubs``) and seeded sampling (``usample``).

Values are *physical*: a number in ``[lo, hi]`` for a ureal, a number in the disc for a
ucomplex, and for an ultidyn a matrix or a python-control system of the element's shape with
``‖Δ‖∞ ≤ bound``.  :func:`close_normalized` substitutes *normalized* values (δ, Δ/bound).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.uncertain import _ssalg
from magrobust.lti.uncertain.system import UncertainSystem, as_uncertain


def _delta_realization(block, value) -> _ssalg.Realization:
    """Normalized value of one block as a realization (shape n_w × n_z)."""
    if block.kind == "ultidyn":
        r = (
            _ssalg.from_control(value)
            if isinstance(value, control.LTI)
            else _ssalg.static(np.asarray(value, dtype=float))
        )
        if (r.n_outputs, r.n_inputs) != block.shape:
            raise InvalidInputError(
                f"value of ultidyn {block.name!r} must be {block.shape[0]}×{block.shape[1]}, "
                f"got {r.n_outputs}×{r.n_inputs}"
            )
        return r
    if np.ndim(value) != 0 or isinstance(value, control.LTI):
        raise InvalidInputError(f"value of {block.kind} {block.name!r} must be a number")
    if np.iscomplexobj(value) and complex(value).imag != 0:
        raise InvalidInputError(
            f"value of {block.kind} {block.name!r}: complex values are not supported (the "
            "fixed part is real)"
        )
    return _ssalg.static([[float(np.real(value))]])


def close_normalized(usys, values: dict) -> UncertainSystem:
    """Substitute normalized values ``{name: δ or Δ}`` (δ real or Δ a matrix or system)."""
    usys = as_uncertain(usys)
    unknown = sorted(set(values) - set(usys.blocks))
    if unknown:
        raise InvalidInputError(
            f"unknown uncertain element(s) {unknown}; this system has {list(usys.blocks)}"
        )
    parts = [usys.realization]
    kept_w, kept_z, occurrences = [], [], []
    feed_w, feed_z = [], []  # (Δ input index of M, output index of the Δ part) pairs
    i = j = 0
    n_in, n_out = usys.realization.n_inputs, usys.realization.n_outputs
    for occ in usys.occurrences:
        if occ.name in values:
            block = usys.blocks[occ.name]
            delta = _delta_realization(block, values[occ.name])
            if block.kind != "ultidyn":
                delta = _ssalg.static(delta.D[0, 0] * np.eye(occ.n_w))
            feed_w.append((list(range(i, i + occ.n_w)), n_out, n_in))
            feed_z.append(list(range(j, j + occ.n_z)))
            parts.append(delta)
            n_in, n_out = n_in + delta.n_inputs, n_out + delta.n_outputs
        else:
            kept_w += list(range(i, i + occ.n_w))
            kept_z += list(range(j, j + occ.n_z))
            occurrences.append(occ)
        i, j = i + occ.n_w, j + occ.n_z
    joined = _ssalg.append(*parts)
    K = np.zeros((joined.n_inputs, joined.n_outputs))
    for (w_idx, delta_out, delta_in), z_idx in zip(feed_w, feed_z, strict=True):
        K[w_idx, delta_out : delta_out + len(w_idx)] = np.eye(len(w_idx))  # w = Δ z
        K[delta_in : delta_in + len(z_idx), z_idx] = np.eye(len(z_idx))  # Δ's input = z
    n_u, n_y = usys.ninputs, usys.noutputs
    ext_in = kept_w + list(range(usys.n_w, usys.n_w + n_u))
    ext_out = kept_z + list(range(usys.n_z, usys.n_z + n_y))
    L = np.zeros((joined.n_inputs, len(ext_in)))
    L[ext_in, np.arange(len(ext_in))] = 1.0
    P = np.zeros((len(ext_out), joined.n_outputs))
    P[np.arange(len(ext_out)), ext_out] = 1.0
    closed = _ssalg.close(joined, K, L, P, np.zeros((len(ext_out), len(ext_in))))
    blocks = {n: b for n, b in usys.blocks.items() if n not in values}
    return UncertainSystem(closed, tuple(occurrences), blocks)


def _normalize(block, value):
    if block.kind == "ultidyn":
        return (
            value * (1.0 / block.bound)
            if isinstance(value, control.LTI)
            else (np.asarray(value, dtype=float) / block.bound)
        )
    if np.ndim(value) != 0 or isinstance(value, control.LTI):
        raise InvalidInputError(f"value of {block.kind} {block.name!r} must be a number")
    return block.normalized(value)


def usubs(usys, values: dict):
    """Substitute physical values for some or all uncertain elements.

    Parameters
    ----------
    usys : UncertainSystem
    values : dict of str to value
        ``{name: value}``: a number for a ureal/ucomplex, a matrix or a python-control
        system for an ultidyn.

    Returns
    -------
    control.StateSpace or UncertainSystem
        A StateSpace when every element is substituted, else the partially substituted
        uncertain system.
    """
    usys = as_uncertain(usys)
    unknown = sorted(set(values) - set(usys.blocks))
    if unknown:
        raise InvalidInputError(
            f"unknown uncertain element(s) {unknown}; this system has {list(usys.blocks)}"
        )
    normalized = {n: _normalize(usys.blocks[n], v) for n, v in values.items()}
    result = close_normalized(usys, normalized)
    return result.nominal if not result.occurrences else result


@dataclass(frozen=True)
class UncertainSamples:
    """Result of :func:`usample`.

    Attributes
    ----------
    systems : tuple of control.StateSpace
        One sampled system per draw.
    values : tuple of dict
        The physical values drawn, per sample (``{name: number or StateSpace}``).
    normalized : tuple of dict
        The same draws normalized (δ, Δ / bound).
    """

    systems: tuple
    values: tuple
    normalized: tuple


def _draw_ltidyn(shape, rng) -> control.StateSpace:
    """A random stable ``D0 + D1 (s - a)/(s + a)`` with ``‖Δ‖∞ ≤ σ(D0) + σ(D1) ≤ 1``."""
    ny, nu = shape
    D0, D1 = rng.standard_normal((2, ny, nu))
    share, scale = rng.uniform(0, 1), rng.uniform(0, 1)
    D0 *= scale * share / max(np.linalg.norm(D0, 2), 1e-300)
    D1 *= scale * (1 - share) / max(np.linalg.norm(D1, 2), 1e-300)
    a = 10.0 ** rng.uniform(-2, 2)
    # (s - a)/(s + a) = 1 - 2a/(s + a): realization with nu states x' = -a x + u
    return control.ss(-a * np.eye(nu), np.eye(nu), -2 * a * D1, D0 + D1)


def usample(usys, n: int, *, seed=None) -> UncertainSamples:
    """Draw n samples of every element uniformly (δ ∈ [-1, 1], |δ| ≤ 1) from a seeded Generator.

    ultidyn samples are random stable first-order systems with ‖Δ‖∞ ≤ 1 (normalized).
    """
    usys = as_uncertain(usys)
    if not isinstance(n, int | np.integer) or n < 1:
        raise InvalidInputError(f"usample needs a positive number of samples, got {n!r}")
    rng = np.random.default_rng(seed)
    systems, values, normalized = [], [], []
    for _ in range(int(n)):
        draw, physical = {}, {}
        for name, block in usys.blocks.items():
            if block.kind == "ultidyn":
                draw[name] = _draw_ltidyn(block.shape, rng)
                physical[name] = draw[name] * block.bound
            elif block.kind == "ureal":
                draw[name] = rng.uniform(-1, 1)
                physical[name] = block.physical(draw[name])
            else:  # ucomplex with a real nominal: a real δ keeps M real
                draw[name] = rng.uniform(-1, 1)
                physical[name] = block.physical(draw[name])
        systems.append(close_normalized(usys, draw).nominal)
        values.append(physical)
        normalized.append(draw)
    return UncertainSamples(tuple(systems), tuple(values), tuple(normalized))
