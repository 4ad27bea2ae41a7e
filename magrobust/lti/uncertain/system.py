"""Uncertain systems as upper LFTs ``Fu(M, Δ)`` and their arithmetic.

An :class:`UncertainSystem` stores the fixed part M (a realization whose *first* inputs and
outputs are the Δ channels ``w_Δ``, ``z_Δ``, followed by the system's inputs u and outputs y)
and the ordered list of block *occurrences*: each time an element enters an expression it adds
one occurrence (its own Δ channels), and :func:`~magrobust.lti.uncertain.lftdata.lftdata`
later groups the occurrences of each element and removes redundant ones.  ``w_Δ = Δ z_Δ``
with Δ = blockdiag(occurrences), each normalized (|δ| ≤ 1, ‖Δ‖∞ ≤ 1).

Numbers, numpy arrays, python-control StateSpace/TransferFunction objects and uncertain
elements combine with ``+ - * /`` (``/`` needs a divisor whose nominal feedthrough is
invertible, so that the inverse is proper), :func:`feedback`, :func:`series` and
:func:`parallel`.  Systems must be proper: build ``k / (m s^2)`` as ``k / m * (1/s)**2`` with
``1/s = control.tf([1], [1, 0])``, or from text with
:func:`~magrobust.lti.uncertain.parse.parse_utf`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.uncertain import _ssalg
from magrobust.lti.uncertain.blocks import Block


@dataclass(frozen=True)
class Occurrence:
    """One appearance of an element: ``n_w`` Δ inputs of M driven by ``n_z`` Δ outputs."""

    name: str
    n_w: int
    n_z: int


@dataclass(frozen=True, eq=False)
class UncertainSystem:
    """``Fu(M, Δ)``: the fixed part M (Δ channels first) and the occurrences of the blocks.

    Attributes
    ----------
    realization : _ssalg.Realization
        M with inputs ``[w_Δ; u]`` and outputs ``[z_Δ; y]``.
    occurrences : tuple of Occurrence
        In the order of the Δ channels.
    blocks : dict of str to Block
        Each element by name, in order of first appearance.
    """

    realization: _ssalg.Realization
    occurrences: tuple[Occurrence, ...]
    blocks: dict

    __array_ufunc__ = None  # numpy arrays defer to our operators (arr * usys -> __rmul__)

    @classmethod
    def from_block(cls, block: Block) -> UncertainSystem:
        ny, nu = block.shape
        N = block.lft_matrix()
        n_w = ny if block.kind == "ultidyn" else 1
        n_z = nu if block.kind == "ultidyn" else 1
        return cls(_ssalg.static(N), (Occurrence(block.name, n_w, n_z),), {block.name: block})

    # -- sizes and views ----------------------------------------------------------------
    @property
    def n_w(self) -> int:
        return sum(o.n_w for o in self.occurrences)

    @property
    def n_z(self) -> int:
        return sum(o.n_z for o in self.occurrences)

    @property
    def ninputs(self) -> int:
        return self.realization.n_inputs - self.n_w

    @property
    def noutputs(self) -> int:
        return self.realization.n_outputs - self.n_z

    @property
    def nominal(self) -> control.StateSpace:
        """The system at Δ = 0 (every parameter at its nominal value)."""
        r = self.realization
        w, z = self.n_w, self.n_z
        return _ssalg.to_control(_ssalg.Realization(r.A, r.B[:, w:], r.C[z:], r.D[z:, w:], r.dt))

    @property
    def M(self) -> control.StateSpace:
        """The fixed part (inputs ``[w_Δ; u]``, outputs ``[z_Δ; y]``), unreduced."""
        return _ssalg.to_control(self.realization)

    def __repr__(self) -> str:
        names = ", ".join(self.blocks) or "none"
        return (
            f"UncertainSystem({self.noutputs}×{self.ninputs}, {self.realization.n_states} "
            f"states, blocks: {names}, {len(self.occurrences)} occurrences)"
        )

    # -- arithmetic ---------------------------------------------------------------------
    def __add__(self, other):
        return parallel(self, other)

    def __radd__(self, other):
        return parallel(other, self)

    def __sub__(self, other):
        return parallel(self, -as_uncertain(other))

    def __rsub__(self, other):
        return parallel(other, -self)

    def __neg__(self):
        return _scale_output(self, -1.0)

    def __mul__(self, other):
        if np.ndim(other) == 0 and not isinstance(other, UncertainSystem | control.LTI):
            return _scale_output(self, float(other))
        return series(other, self)

    def __rmul__(self, other):
        if np.ndim(other) == 0 and not isinstance(other, UncertainSystem | control.LTI):
            return _scale_output(self, float(other))
        return series(self, other)

    def __truediv__(self, other):
        return self * inverse(other)

    def __rtruediv__(self, other):
        return as_uncertain(other) * inverse(self)

    def __pow__(self, exponent: int):
        if not isinstance(exponent, int | np.integer) or exponent < 0:
            raise InvalidInputError(
                f"an uncertain system's power must be an integer ≥ 0 "
                f"(use 1/x for inverses), got {exponent!r}"
            )
        result = as_uncertain(np.eye(self.ninputs))
        for _ in range(int(exponent)):
            result = series(result, self)
        return result


def as_uncertain(value) -> UncertainSystem:
    """A number, array, python-control system or uncertain system as an UncertainSystem."""
    if isinstance(value, UncertainSystem):
        return value
    if isinstance(value, control.StateSpace | control.TransferFunction):
        return UncertainSystem(_ssalg.from_control(value), (), {})
    try:
        matrix = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(
            f"cannot use a {type(value).__name__} in uncertain-system arithmetic"
        ) from None
    if matrix.ndim > 2 or not np.all(np.isfinite(matrix)):
        raise InvalidInputError("a gain in uncertain-system arithmetic must be a finite matrix")
    return UncertainSystem(_ssalg.static(matrix), (), {})


def merged_blocks(*systems: UncertainSystem) -> dict:
    """The union of the block dictionaries; one name declared twice differently is an error."""
    merged: dict = {}
    for system in systems:
        for name, block in system.blocks.items():
            if name in merged and merged[name] != block:
                raise InvalidInputError(
                    f"uncertain element {name!r} is declared twice with different values: "
                    f"{merged[name]} and {block}"
                )
            merged.setdefault(name, block)
    return merged


def combine(systems, K, L, P, Q) -> UncertainSystem:
    """Interconnect systems by a static map on their plain (non-Δ) channels.

    The systems' plain inputs u_all (stacked in order) are ``K y_all + L e`` and the result's
    outputs are ``P y_all + Q e``; the Δ channels of all systems pass through, first.
    """
    systems = [as_uncertain(s) for s in systems]
    blocks = merged_blocks(*systems)
    joined = _ssalg.append(*(s.realization for s in systems))
    in_w, in_u, out_z, out_y = [], [], [], []
    i = j = 0
    for s in systems:
        in_w += list(range(i, i + s.n_w))
        in_u += list(range(i + s.n_w, i + s.realization.n_inputs))
        out_z += list(range(j, j + s.n_z))
        out_y += list(range(j + s.n_z, j + s.realization.n_outputs))
        i, j = i + s.realization.n_inputs, j + s.realization.n_outputs
    joined = _ssalg.permute(joined, in_w + in_u, out_z + out_y)
    nw, nz = len(in_w), len(out_z)
    K, L, P, Q = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (K, L, P, Q))
    n_e, n_q = L.shape[1], P.shape[0]
    K_full = np.zeros((nw + len(in_u), nz + len(out_y)))
    K_full[nw:, nz:] = K
    L_full = np.zeros((nw + len(in_u), nw + n_e))
    L_full[:nw, :nw] = np.eye(nw)
    L_full[nw:, nw:] = L
    P_full = np.zeros((nz + n_q, nz + len(out_y)))
    P_full[:nz, :nz] = np.eye(nz)
    P_full[nz:, nz:] = P
    Q_full = np.zeros((nz + n_q, nw + n_e))
    Q_full[nz:, nw:] = Q
    closed = _ssalg.close(joined, K_full, L_full, P_full, Q_full)
    occurrences = tuple(o for s in systems for o in s.occurrences)
    return UncertainSystem(closed, occurrences, blocks)


def _scale_output(system: UncertainSystem, factor: float) -> UncertainSystem:
    n = system.noutputs
    m = system.ninputs
    return combine([system], np.zeros((m, n)), np.eye(m), factor * np.eye(n), np.zeros((n, m)))


def _sizes(a: UncertainSystem, b: UncertainSystem, operation: str) -> None:
    if (a.noutputs, a.ninputs) != (b.noutputs, b.ninputs):
        raise InvalidInputError(
            f"{operation}: sizes {a.noutputs}×{a.ninputs} and {b.noutputs}×{b.ninputs} differ"
        )


def parallel(sys1, sys2) -> UncertainSystem:
    """``sys1 + sys2`` (same input, outputs added); a scalar is added to every entry."""
    a, b = as_uncertain(sys1), as_uncertain(sys2)
    if np.ndim(sys1) == 0 and not isinstance(sys1, UncertainSystem | control.LTI):
        a = as_uncertain(float(sys1) * np.ones((b.noutputs, b.ninputs)))
    if np.ndim(sys2) == 0 and not isinstance(sys2, UncertainSystem | control.LTI):
        b = as_uncertain(float(sys2) * np.ones((a.noutputs, a.ninputs)))
    _sizes(a, b, "parallel")
    n, m = a.noutputs, a.ninputs
    K = np.zeros((2 * m, 2 * n))
    L = np.vstack([np.eye(m), np.eye(m)])
    P = np.hstack([np.eye(n), np.eye(n)])
    return combine([a, b], K, L, P, np.zeros((n, m)))


def series(sys1, sys2) -> UncertainSystem:
    """``sys2 * sys1``: the output of sys1 drives sys2 (python-control's convention)."""
    first, second = as_uncertain(sys1), as_uncertain(sys2)
    if first.noutputs != second.ninputs:
        raise InvalidInputError(
            f"series: the first system has {first.noutputs} outputs but the second "
            f"{second.ninputs} inputs"
        )
    m1, n1, n2 = first.ninputs, first.noutputs, second.noutputs
    K = np.zeros((m1 + n1, n1 + n2))
    K[m1:, :n1] = np.eye(n1)  # u_second = y_first
    L = np.vstack([np.eye(m1), np.zeros((n1, m1))])
    P = np.hstack([np.zeros((n2, n1)), np.eye(n2)])
    return combine([first, second], K, L, P, np.zeros((n2, m1)))


def feedback(sys1, sys2=1, sign=-1) -> UncertainSystem:
    """Close ``u1 = r + sign · sys2(y1)``; returns r → y1 (python-control's convention)."""
    forward, back = as_uncertain(sys1), as_uncertain(sys2)
    if np.ndim(sys2) == 0 and not isinstance(sys2, UncertainSystem | control.LTI):
        back = as_uncertain(float(sys2) * np.eye(forward.noutputs))
    if (back.ninputs, back.noutputs) != (forward.noutputs, forward.ninputs):
        raise InvalidInputError("feedback: the feedback system's size does not fit the forward")
    m, n = forward.ninputs, forward.noutputs
    K = np.zeros((m + n, n + m))
    K[:m, n:] = sign * np.eye(m)  # u1 = r + sign y2
    K[m:, :n] = np.eye(n)  # u2 = y1
    L = np.vstack([np.eye(m), np.zeros((n, m))])
    P = np.hstack([np.eye(n), np.zeros((n, m))])
    return combine([forward, back], K, L, P, np.zeros((n, m)))


def inverse(system) -> UncertainSystem:
    """The inverse system (square, with an invertible nominal feedthrough)."""
    s = as_uncertain(system)
    return UncertainSystem(
        _ssalg.invert_channel(s.realization, s.n_w, s.n_z), s.occurrences, dict(s.blocks)
    )
