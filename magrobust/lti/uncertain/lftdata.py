"""``lftdata``: the fixed part M and the normalized Δ blocks of an uncertain system.

Convention: **Δ channels first.**  M has inputs ``[w_Δ; u]`` and outputs ``[z_Δ; y]`` with
``w_Δ = Δ z_Δ``, Δ = blockdiag(block 1, block 2, ...) in the order of :attr:`LftData.names`,
so ``Fu(M, Δ)`` is the uncertain system.  ``mussv(M11(jω), blocks)`` takes the Δ part of M's
frequency response directly, and for ``musyn`` the Δ channels are the first non-control
channels (append the performance channels after them and the controls last, as DESIGN.md asks);
a controller closes the last channels with python-control's ``M.lft(K)``.

How repetitions are minimized
-----------------------------
1. Construction: each appearance of an element in an expression adds one occurrence (one Δ
   channel for a scalar).  The text parser realizes a polynomial by Horner's scheme in 1/s, so
   a parameter that appears in a coefficient appears once per coefficient, not once per power.
2. Reduction: for each scalar element (ureal, ucomplex) all its occurrences are merged into
   one repeated block δ I_r, then the column block of ``[B; D]`` that its r Δ inputs feed and
   the row block of ``[C, D]`` its r Δ outputs read are compressed by SVD to their numerical
   rank (relative tolerance 1e-10).  Since δ I commutes with any matrix, ``L R δ z = L δ (R z)``
   is exact, so this removes every repetition that a rank test can see.  Full ultidyn blocks
   are not reduced; an ultidyn used twice stays two independent full blocks (conservative).

For ``k/(m1 m2 s^4 + k (m1 + m2) s^2)`` the construction gives 6 occurrences (k in the
numerator and in the s^2 coefficient, m1 and m2 in the s^4 and s^2 coefficients).  Parsed
from text, the reduction leaves 5 real Δ channels (k twice, m1 twice, m2 once); built by the
arithmetic ``k p^4 / (m1 m2 + k (m1 + m2) p^2)`` with ``p = 1/s`` it leaves all 6 (k, m1, m2
twice each).  ``tests/test_uncertain.py`` checks both against the formula.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from magrobust.errors import InvalidInputError
from magrobust.lti.uncertain import _ssalg
from magrobust.lti.uncertain.sampling import close_normalized
from magrobust.lti.uncertain.system import Occurrence, UncertainSystem, as_uncertain

_RANK_RTOL = 1e-10


@dataclass(frozen=True)
class LftData:
    """Result of :func:`lftdata`.

    Attributes
    ----------
    M : control.StateSpace
        Fixed part, inputs ``[w_Δ; u]``, outputs ``[z_Δ; y]`` (Δ channels first).
    blocks : numpy.ndarray of int, shape (m, 2)
        MATLAB block format, one row per block: ``[-r, 0]`` repeated real δ I_r (ureal),
        ``[r, 0]`` repeated complex δ I_r (ucomplex), ``[ny, nu]`` full complex (ultidyn).
    names : tuple of str
        Element name of each block row.
    repetitions : tuple of int
        Δ channels per block row (r for scalars, 1 for a full block).
    elements : dict of str to Block
        The element descriptors (nominal, range, bound).
    n_w, n_z : int
        Number of Δ inputs and outputs of M.
    """

    M: control.StateSpace
    blocks: np.ndarray
    names: tuple
    repetitions: tuple
    elements: dict
    n_w: int
    n_z: int
    _usys: UncertainSystem

    def close(self, values: dict) -> control.StateSpace:
        """``Fu(M, Δ)`` at normalized values ``{name: δ or Δ}`` (all elements)."""
        missing = sorted(set(self.elements) - set(values))
        if missing:
            raise InvalidInputError(f"lft needs a value for every element; missing {missing}")
        return close_normalized(self._usys, values).nominal

    @property
    def uncertain_system(self) -> UncertainSystem:
        """The reduced model as an UncertainSystem (same Fu(M, Δ))."""
        return self._usys


def lftdata(usys) -> LftData:
    """Pull the uncertainty out of an uncertain system into ``Fu(M, Δ)`` (see module doc)."""
    usys = as_uncertain(usys)
    r = usys.realization
    w_ranges, z_ranges = {}, {}
    i = j = 0
    for occ in usys.occurrences:
        w_ranges.setdefault(occ.name, []).append(list(range(i, i + occ.n_w)))
        z_ranges.setdefault(occ.name, []).append(list(range(j, j + occ.n_z)))
        i, j = i + occ.n_w, j + occ.n_z
    names = [n for n in usys.blocks if n in w_ranges]
    n_w, n_z = usys.n_w, usys.n_z
    in_order = [k for n in names for rng in w_ranges[n] for k in rng]
    out_order = [k for n in names for rng in z_ranges[n] for k in rng]
    r = _ssalg.permute(
        r, in_order + list(range(n_w, r.n_inputs)), out_order + list(range(n_z, r.n_outputs))
    )
    occurrences = []
    rows, row_names, reps = [], [], []
    w0 = z0 = 0
    for name in names:
        block = usys.blocks[name]
        count_w = sum(len(x) for x in w_ranges[name])
        count_z = sum(len(x) for x in z_ranges[name])
        if block.kind == "ultidyn":
            for _ in w_ranges[name]:
                occurrences.append(Occurrence(name, *block.shape))
                rows.append(list(block.shape))
                row_names.append(name)
                reps.append(1)
            w0, z0 = w0 + count_w, z0 + count_z
            continue
        r, kept = _reduce_scalar(r, w0, z0, count_w)
        occurrences.append(Occurrence(name, kept, kept))
        rows.append([-kept if block.kind == "ureal" else kept, 0])
        row_names.append(name)
        reps.append(kept)
        w0, z0 = w0 + kept, z0 + kept
    reduced = UncertainSystem(r, tuple(occurrences), {n: usys.blocks[n] for n in names})
    return LftData(
        M=_ssalg.to_control(r),
        blocks=np.array(rows, dtype=int).reshape(-1, 2),
        names=tuple(row_names),
        repetitions=tuple(reps),
        elements=dict(reduced.blocks),
        n_w=w0,
        n_z=z0,
        _usys=reduced,
    )


def _rank_factor(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """X = F G with F having full column rank (numerical rank by SVD)."""
    if X.size == 0:
        return X[:, :0], np.zeros((0, X.shape[1]))
    U, s, Vt = np.linalg.svd(X, full_matrices=False)
    rank = int(np.sum(s > _RANK_RTOL * max(s[0], 1e-300))) if s.size else 0
    return U[:, :rank] * s[:rank], Vt[:rank]


def _reduce_scalar(r: _ssalg.Realization, w0: int, z0: int, count: int):
    """Compress the δ I_count channels at inputs w0.. and outputs z0.. to their rank."""
    # 1. columns: [B; D][:, w] = F G  ->  new inputs w' = δ (G z), outputs z' = G z
    cols = slice(w0, w0 + count)
    F, G = _rank_factor(np.vstack([r.B[:, cols], r.D[:, cols]]))
    q = F.shape[1]
    n = r.n_states
    B = np.hstack([r.B[:, :w0], F[:n], r.B[:, w0 + count :]])
    D = np.hstack([r.D[:, :w0], F[n:], r.D[:, w0 + count :]])
    zrows = slice(z0, z0 + count)
    C_z, D_z = G @ r.C[zrows], G @ D[zrows]
    C = np.vstack([r.C[:z0], C_z, r.C[z0 + count :]])
    D = np.vstack([D[:z0], D_z, D[z0 + count :]])
    r = _ssalg.Realization(r.A, B, C, D, r.dt)
    # 2. rows: [C, D][z', :] = H J  ->  outputs z'' = J [x; v], inputs w' = H δ z''
    zrows = slice(z0, z0 + q)
    H, J = _rank_factor(np.hstack([r.C[zrows], r.D[zrows]]))
    p = H.shape[1]
    C = np.vstack([r.C[:z0], J[:, :n], r.C[z0 + q :]])
    D = np.vstack([r.D[:z0], J[:, n:], r.D[z0 + q :]])
    # w' columns get multiplied by H: x' = ... + B_w' H w'', and D likewise
    cols = slice(w0, w0 + q)
    B = np.hstack([r.B[:, :w0], r.B[:, cols] @ H, r.B[:, w0 + q :]])
    D = np.hstack([D[:, :w0], D[:, cols] @ H, D[:, w0 + q :]])
    return _ssalg.Realization(r.A, B, C, D, r.dt), p
