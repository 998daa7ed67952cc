"""Static solves with the track's stiffness, K_T u = f, by the rail/support Schur complement.

K_T couples few DOFs densely and many sparsely. Among themselves the rail modes
couple only through the fasteners, and on uniformly spaced fasteners Φᵀ Φ is
diagonal up to aliasing (discrete-sine orthogonality, ``TrackModel.phi_t_phi``), so
the rail block A is made of tiny blocks. The supports (slab modes, slab rigid
lateral motion, or blocks) number a few hundred to a few thousand, but each
couples with every rail mode: B is dense. With K_T = [[A, B], [Bᵀ, C]]:

    S = C − Bᵀ A⁻¹ B  (dense, SPD),    u_s = S⁻¹ (f_s − Bᵀ A⁻¹ f_r),    u_r = A⁻¹ f_r − (A⁻¹ B) u_s.

A general sparse LU of the same matrix (10⁷ non-zeros on the seed track) took
3 s to factorise and 2 s per block of contact loads; this takes a fraction of that.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spl


class TrackFlexibility:
    """Factorised K_T for repeated static solves.

    Parameters
    ----------
    stiffness : sparse (n, n)
        Track stiffness, rail DOFs first (``TrackModel.blocks`` order), then the supports.
    n_rail : int
        Number of rail DOFs (all directions and rails).
    """

    def __init__(self, stiffness, n_rail: int):
        k = sp.csr_matrix(stiffness)
        n = k.shape[0]
        if not 0 < n_rail <= n:
            raise ValueError(f"n_rail must be in 1..{n}, got {n_rail}")
        self.n = n
        self.n_rail = int(n_rail)
        self._a = spl.splu(k[:n_rail, :n_rail].tocsc())
        self._n_support = n - n_rail
        if self._n_support:
            b = k[:n_rail, n_rail:].toarray()
            c = k[n_rail:, n_rail:].toarray()
            self._a_inv_b = self._a.solve(b)
            schur = c - b.T @ self._a_inv_b
            self._b = b
            self._schur = sla.cho_factor(0.5 * (schur + schur.T))

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """u = K_T⁻¹ rhs for one vector (n,) or a block of columns (n, m)."""
        f = np.asarray(rhs, dtype=float)
        one = f.ndim == 1
        f = f.reshape(self.n, -1)
        nr = self.n_rail
        y = self._a.solve(np.ascontiguousarray(f[:nr]))
        if not self._n_support:
            u = y
        else:
            us = sla.cho_solve(self._schur, f[nr:] - self._b.T @ y)
            u = np.vstack([y - self._a_inv_b @ us, us])
        return u[:, 0] if one else u
