"""The D-G LMI upper bound of the structured singular value (mixed real/complex μ).

:func:`lmi_upper` (per frequency, Clarabel) is the D-G upper bound of Fan, Tits & Doyle
(1991) with full Hermitian D_i for repeated scalars and G_i for real blocks,

    M^H D_z M + j (M^H G - G^H M) - β² D_w ⪯ 0,

minimized over β by a Dinkelbach-type iteration: at β_k the SDP minimizes the largest
eigenvalue of the left side, and β_{k+1} is the exact smallest β certified by the (D, G) it
returns (a generalized eigenvalue), so every iterate is a certified bound and the sequence
decreases monotonically.
"""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.linalg
import scipy.sparse

from magrobust.synthesis.blocks import FULL, REAL, BlockStructure


def _hermitian_basis(n):
    """Real basis of the n×n Hermitian matrices (n² elements)."""
    out = []
    for i in range(n):
        E = np.zeros((n, n), dtype=complex)
        E[i, i] = 1.0
        out.append(E)
    for i in range(n):
        for j in range(i + 1, n):
            E = np.zeros((n, n), dtype=complex)
            E[i, j] = E[j, i] = 1.0
            out.append(E)
            F = np.zeros((n, n), dtype=complex)
            F[i, j], F[j, i] = 1j, -1j
            out.append(F)
    return out


def _svec_embedded(H):
    """Clarabel PSD-triangle vector (upper triangle by columns, √2 off-diagonal) of the real
    symmetric embedding [[Re H, -Im H], [Im H, Re H]] of each Hermitian H[..., n, n]."""
    R = np.concatenate(
        [np.concatenate([H.real, -H.imag], -1), np.concatenate([H.imag, H.real], -1)], -2
    )
    n2 = R.shape[-1]
    rows, cols = np.triu_indices(n2)
    order = np.lexsort((rows, cols))  # column-major upper triangle
    rows, cols = rows[order], cols[order]
    weight = np.where(rows == cols, 1.0, np.sqrt(2.0))
    return R[..., rows, cols] * weight


# A (D, G) certificate counts only when two computations of its β agree to this relative
# accuracy (or to _CERTIFICATE_ATOL of the normalized start bound 1): the generalized
# eigenvalue of (L, Dw) and the eigenvalue of R⁻ᴴ L R⁻¹ assembled from factors (Dw = Rᴴ R).
# On badly scaled data the D and G terms can cancel to a β² far below their size, and the two
# then differ by factors (2.4 in a case of issue 13 B.5): the bound would be rounding noise.
_CERTIFICATE_RTOL = 1e-6
_CERTIFICATE_ATOL = 1e-9


class LmiUpperBound:
    """The D-G LMI bound of one block structure, solved with Clarabel.

    The SDP at a trial β (M normalized so that the start bound is 1) is

        minimize t  subject to  M^H D_z M + j(M^H G - G^H M) - β² D_w ⪯ t I,
        tr D_w = n_w,  D_i ⪰ 0,  -c I ⪯ G_i ⪯ c I,

    assembled directly in Clarabel's conic form (the data are a few dense matrices, so this
    avoids a modelling layer's per-solve overhead).  The bound c on G (relative to the
    normalized M) keeps the SDP bounded when μ is near 0; it can only make the bound more
    conservative, never invalid.
    """

    def __init__(self, structure: BlockStructure, g_limit=100.0):
        self.structure = structure
        nz, nw = structure.n_z, structure.n_w
        self.dz, self.dw, self.gg = [], [], []  # per variable: contribution to Dz, Dw, G
        self._psd_blocks = []
        self._g_blocks = []
        for blk in structure.blocks:
            Pz = np.zeros((nz, blk.cols))
            Pz[blk.z_slice, :] = np.eye(blk.cols)
            Pw = np.zeros((nw, blk.rows))
            Pw[blk.w_slice, :] = np.eye(blk.rows)
            start = len(self.dz)
            if blk.kind == FULL:
                basis = [np.eye(1)]
                self.dz.append(Pz @ Pz.T + 0j)
                self.dw.append(Pw @ Pw.T + 0j)
                self.gg.append(np.zeros((nz, nw), dtype=complex))
            else:
                basis = _hermitian_basis(blk.rows)
                for E in basis:
                    self.dz.append(Pz @ E @ Pz.T)
                    self.dw.append(Pw @ E @ Pw.T)
                    self.gg.append(np.zeros((nz, nw), dtype=complex))
            self._psd_blocks.append((range(start, len(self.dz)), basis))
            if blk.kind == REAL:
                start = len(self.dz)
                basis = _hermitian_basis(blk.rows)
                for E in basis:
                    self.dz.append(np.zeros((nz, nz), dtype=complex))
                    self.dw.append(np.zeros((nw, nw), dtype=complex))
                    self.gg.append(Pz @ E @ Pw.T)
                self._g_blocks.append((range(start, len(self.dz)), basis))
        self.n_var = len(self.dz) + 1  # last variable is t
        self.g_limit = g_limit
        self.dz = np.array(self.dz)
        self.dw = np.array(self.dw)
        self.gg = np.array(self.gg)
        # Constant rows: trace normalization, D_i ⪰ 0, G box.
        rows_A, rows_b, cone_list = [], [], []
        trace_row = np.r_[np.trace(self.dw, axis1=1, axis2=2).real, 0.0]
        rows_A.append(trace_row[None, :])
        rows_b.append(np.array([float(nw)]))

        self._clarabel = clarabel
        cone_list.append(clarabel.ZeroConeT(1))
        for idx, basis in self._psd_blocks:
            sv = _svec_embedded(np.array(basis))  # (nb, len)
            Ab = np.zeros((sv.shape[1], self.n_var))
            Ab[:, list(idx)] = -sv.T
            rows_A.append(Ab)
            rows_b.append(np.zeros(sv.shape[1]))
            cone_list.append(clarabel.PSDTriangleConeT(2 * basis[0].shape[0]))
        for idx, basis in self._g_blocks:
            n = basis[0].shape[0]
            sv = _svec_embedded(np.array(basis))
            lim = _svec_embedded(g_limit * np.eye(n)[None])[0]
            for sign in (1.0, -1.0):  # c I - G ⪰ 0 and c I + G ⪰ 0
                Ab = np.zeros((sv.shape[1], self.n_var))
                Ab[:, list(idx)] = sign * sv.T
                rows_A.append(Ab)
                rows_b.append(lim)
                cone_list.append(clarabel.PSDTriangleConeT(2 * n))
        self._A_const = np.vstack(rows_A)
        self._b_const = np.concatenate(rows_b)
        self._cones_const = cone_list
        self._eye_svec = _svec_embedded(np.eye(nw)[None])[0]
        self._dw_svec = _svec_embedded(self.dw)
        self._settings = clarabel.DefaultSettings()
        self._settings.verbose = False
        # The certificate is recomputed exactly from (D, G), so moderate accuracy suffices.
        self._settings.tol_gap_rel = 1e-6
        self._settings.tol_gap_abs = 1e-7
        self._settings.tol_feas = 1e-7
        self._settings.tol_ktratio = 1e-5
        self._settings.max_threads = 1
        self._settings.presolve_enable = False
        # Retry settings for an SDP the first settings cannot solve (badly scaled data): looser
        # tolerances and more equilibration; the bound stays exact, it is recomputed from (D, G).
        self._retry = clarabel.DefaultSettings()
        for name in ("verbose", "max_threads", "presolve_enable"):
            setattr(self._retry, name, getattr(self._settings, name))
        self._retry.tol_gap_rel = 1e-4
        self._retry.tol_gap_abs = 1e-5
        self._retry.tol_feas = 1e-5
        self._retry.tol_ktratio = 1e-3
        self._retry.equilibrate_max_iter = 50
        self._retry.max_iter = 400

    def _solve_sdp(self, Mn, Lm, beta, ref_svec):
        """One SDP at β (min t with the LMI ⪯ t·D_ref); returns the variable vector or None.

        Retried with looser settings when Clarabel does not converge; the last finite iterate
        is returned even then, since only the β that its (D, G) certifies exactly is used.
        """
        import scipy.sparse

        L_svec = Lm - beta**2 * self._dw_svec  # (n_var-1, len)
        A_lmi = np.hstack([L_svec.T, -ref_svec[:, None]])
        A = np.vstack([self._A_const, A_lmi])
        b = np.concatenate([self._b_const, np.zeros(A_lmi.shape[0])])
        cones = [*self._cones_const, self._clarabel.PSDTriangleConeT(2 * Mn.shape[1])]
        q = np.zeros(self.n_var)
        q[-1] = 1.0
        P = scipy.sparse.csc_matrix((self.n_var, self.n_var))
        A = scipy.sparse.csc_matrix(A)
        last = None
        for settings in (self._settings, self._retry):
            sol = self._clarabel.DefaultSolver(P, q, A, b, cones, settings).solve()
            x = np.asarray(sol.x)
            if str(sol.status) in ("Solved", "AlmostSolved"):
                return x
            if x.size == self.n_var and np.all(np.isfinite(x)):
                last = x
        # An unconverged iterate still gives a valid bound: the caller certifies (D, G) exactly.
        return last

    def scalings(self, x):
        """(Dz, Dw, G) from the variable vector."""
        c = x[:-1]
        return (
            np.tensordot(c, self.dz, axes=1),
            np.tensordot(c, self.dw, axes=1),
            np.tensordot(c, self.gg, axes=1),
        )

    def certified_beta(self, M, Dz, Dw, G):
        """Smallest β with M^H Dz M + j(M^H G - G^H M) ⪯ β² Dw, or inf.

        inf when Dw is singular or when two computations of β disagree (see
        ``_CERTIFICATE_RTOL``); otherwise the larger of the two.  M is normalized so that the
        start bound is 1 (see :meth:`solve`), which sets the absolute tolerance.
        """
        Dz = 0.5 * (Dz + Dz.conj().T)
        Dw = 0.5 * (Dw + Dw.conj().T)
        L = M.conj().T @ Dz @ M + 1j * (M.conj().T @ G - G.conj().T @ M)
        L = 0.5 * (L + L.conj().T)
        try:
            generalized = scipy.linalg.eigh(L, Dw, eigvals_only=True)[-1]
            R = np.linalg.cholesky(Dw).conj().T  # Dw = Rᴴ R
            w, U = np.linalg.eigh(Dz)
        except (np.linalg.LinAlgError, ValueError):
            return np.inf
        Sz = (U * np.sqrt(np.maximum(w, 0.0))) @ U.conj().T
        Y = scipy.linalg.solve_triangular(R, (Sz @ M).T, trans="T").T  # Dz^½ M R⁻¹
        H = scipy.linalg.solve_triangular(R, M.conj().T @ G, trans="C")  # R⁻ᴴ Mᴴ G
        H = scipy.linalg.solve_triangular(R, H.conj().T, trans="C").conj().T  # … R⁻¹
        T = Y.conj().T @ Y + 1j * (H - H.conj().T)
        factored = np.linalg.eigvalsh(0.5 * (T + T.conj().T))[-1]
        betas = np.sqrt(np.maximum([generalized, factored], 0.0))
        if not np.all(np.isfinite(betas)):
            return np.inf
        if betas.max() - betas.min() > _CERTIFICATE_RTOL * betas.max() + _CERTIFICATE_ATOL:
            return np.inf
        return float(betas.max())

    def solve(self, M, beta_start, beta_floor=0.0, tol=1e-4, dw_start=None, max_iter=12):
        """Minimize the certified β from ``beta_start`` (a known upper bound) downwards.

        Each step solves min t s.t. L(D, G) - β_k² D_w ⪯ t D_w^(k) with the previous D_w^(k)
        as reference (the normalized Dinkelbach method of Crouzeix, Ferland & Schaible 1985 for
        generalized fractional programs, superlinear) and takes β_{k+1} as the exact bound
        certified by the new (D, G).

        Returns (beta, Dz, Dw, G); beta = inf when no SDP iteration succeeded.
        """
        scale = max(beta_start, 1e-300)
        Mn = M / scale  # conditioning: the normalized bound starts at 1
        Mh = Mn.conj().T
        L = Mh @ self.dz @ Mn + 1j * (Mh @ self.gg - self.gg.conj().transpose(0, 2, 1) @ Mn)
        Lm = _svec_embedded(0.5 * (L + L.conj().transpose(0, 2, 1)))
        best = (np.inf, None, None, None)
        beta = 1.0
        ref = np.eye(M.shape[1]) if dw_start is None else dw_start
        ref = ref * (M.shape[1] / np.trace(ref).real)
        for _ in range(max_iter):
            x = self._solve_sdp(Mn, Lm, beta, _svec_embedded(ref[None])[0])
            if x is None:
                break
            Dz, Dw, G = self.scalings(x)
            # Strict positive definiteness keeps the certificate a valid (nearby) D.
            eps = 1e-10 * max(np.trace(Dw).real, 1e-300) / Dw.shape[0]
            Dz = Dz + eps * np.eye(Dz.shape[0])
            Dw = Dw + eps * np.eye(Dw.shape[0])
            new = self.certified_beta(Mn, Dz, Dw, G)
            if new < best[0]:
                best = (new, Dz, Dw, G)
            if not new < beta * (1.0 - 0.1 * tol) or new * scale <= beta_floor * (1 + tol):
                break
            beta, ref = new, 0.5 * (Dw + Dw.conj().T)
        if best[1] is None:
            return np.inf, None, None, None
        beta, Dz, Dw, G = best
        return beta * scale, Dz, Dw, G * scale
