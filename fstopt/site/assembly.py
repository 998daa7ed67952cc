"""Global stiffness, mass and damping matrices of a box mesh.

Every element is a scaled unit cube, so its stiffness is a linear combination
of 18 fixed matrices (:func:`fstopt.site.elements.elastic_blocks`) with
coefficients V λ / (h_p h_q) and V μ / (h_p h_q); its mass is ρ V times the
unit-cube mass. Assembly is then one small matrix product per chunk of
elements and a scatter into a node-block (3 × 3) sparsity pattern computed once
and shared by K, M and C.

Damping is Rayleigh per element, C_e = a_e M_e + b_e K_e, so each material (and
each viscous-spring boundary element, b_e = η') carries its own coefficients
(seed eq. 8).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .elements import elastic_blocks
from .mesh import BoxMesh


@dataclass
class ElementProperties:
    """Per-element material data for assembly (all arrays of length n_elements).

    Attributes
    ----------
    lame_lambda_pa, shear_modulus_pa
        Lamé constants λ and μ [Pa].
    density_kg_m3
        Mass density [kg/m³] (0 for massless boundary elements).
    mass_damping_1_s
        Rayleigh mass coefficient a [1/s].
    stiffness_damping_s
        Rayleigh stiffness coefficient b [s].
    """

    lame_lambda_pa: np.ndarray
    shear_modulus_pa: np.ndarray
    density_kg_m3: np.ndarray
    mass_damping_1_s: np.ndarray
    stiffness_damping_s: np.ndarray


@dataclass
class Matrices:
    """Sparse CSR matrices of the mesh, all on the same sparsity pattern."""

    stiffness: sp.csr_matrix
    mass: sp.csr_matrix
    damping: sp.csr_matrix


def element_matrices(mesh: BoxMesh, props: ElementProperties, elements: np.ndarray):
    """Stiffness and mass of the given elements, (n, 3m, 3m) each."""
    L, G = _blocks(mesh.kind)
    h = mesh.element_size_m[elements]
    vol = h.prod(axis=1)
    geo = vol[:, None, None] / (h[:, :, None] * h[:, None, :])  # (n, 3, 3)
    coef = np.concatenate(
        [
            (geo * props.lame_lambda_pa[elements, None, None]).reshape(-1, 9),
            (geo * props.shear_modulus_pa[elements, None, None]).reshape(-1, 9),
        ],
        axis=1,
    )
    m = L.shape[-1]
    stacked = np.concatenate([L.reshape(9, -1), G.reshape(9, -1)], axis=0)
    ke = (coef @ stacked).reshape(-1, m, m)
    ref_mass = mesh.reference.mass
    me_scalar = (props.density_kg_m3[elements] * vol)[:, None, None] * ref_mass[None]
    return ke, me_scalar


_BLOCK_CACHE: dict[str, tuple[np.ndarray, np.ndarray]] = {}


def _blocks(kind: str):
    if kind not in _BLOCK_CACHE:
        _BLOCK_CACHE[kind] = elastic_blocks(kind)
    return _BLOCK_CACHE[kind]


class NodePattern:
    """Node-pair sparsity of a mesh: the union of element node pairs, sorted by (row, column)."""

    def __init__(self, element_nodes: np.ndarray, n_nodes: int):
        n_el, m = element_nodes.shape
        self.n_nodes = n_nodes
        self.n_local = m
        rows = np.repeat(element_nodes, m, axis=1)
        cols = np.tile(element_nodes, (1, m))
        key = rows.astype(np.int64) * n_nodes + cols
        uniq, inverse = np.unique(key.ravel(), return_inverse=True)
        self.inverse = inverse.reshape(n_el, m * m)
        self.block_rows = uniq // n_nodes
        self.block_cols = uniq % n_nodes
        self.n_blocks = uniq.size
        self.indptr = np.concatenate([[0], np.cumsum(np.bincount(self.block_rows, minlength=n_nodes))])

    def scatter(self, values: np.ndarray, elements: np.ndarray, out: np.ndarray) -> None:
        """Add element node-block values (n, m, m, 3, 3) into ``out`` (n_blocks, 3, 3)."""
        idx = self.inverse[elements].ravel()
        vals = values.reshape(-1, 9)
        flat = out.reshape(-1, 9)
        for c in range(9):
            flat[:, c] += np.bincount(idx, weights=vals[:, c], minlength=self.n_blocks)

    def to_csr(self, blocks: np.ndarray) -> sp.csr_matrix:
        n = 3 * self.n_nodes
        bsr = sp.bsr_matrix((blocks, self.block_cols, self.indptr), shape=(n, n))
        out = bsr.tocsr()
        out.sort_indices()
        return out


def assemble(mesh: BoxMesh, props: ElementProperties, *, chunk: int = 4000) -> Matrices:
    """Assemble K, M and the Rayleigh damping C = Σ_e (a_e M_e + b_e K_e).

    Parameters
    ----------
    mesh
        The mesh.
    props
        Per-element properties.
    chunk
        Elements per vectorised batch (bounds the temporary memory).

    Returns
    -------
    Matrices
        Symmetric CSR matrices of size 3 n_nodes, dofs node-major.
    """
    pattern = NodePattern(mesh.element_nodes, mesh.n_nodes)
    m = mesh.reference.n_nodes
    kb = np.zeros((pattern.n_blocks, 3, 3))
    mb = np.zeros((pattern.n_blocks, 3, 3))
    cb = np.zeros((pattern.n_blocks, 3, 3))
    eye = np.eye(3)
    for start in range(0, mesh.n_elements, chunk):
        el = np.arange(start, min(start + chunk, mesh.n_elements))
        ke, me = element_matrices(mesh, props, el)
        # (n, 3m, 3m) node-major -> (n, m, m, 3, 3) node blocks
        kn = ke.reshape(-1, m, 3, m, 3).transpose(0, 1, 3, 2, 4)
        mn = me[:, :, :, None, None] * eye[None, None, None]
        pattern.scatter(kn, el, kb)
        pattern.scatter(mn, el, mb)
        a = props.mass_damping_1_s[el][:, None, None, None, None]
        b = props.stiffness_damping_s[el][:, None, None, None, None]
        pattern.scatter(a * mn + b * kn, el, cb)
    return Matrices(pattern.to_csr(kb), pattern.to_csr(mb), pattern.to_csr(cb))


def surface_matrix(mesh: BoxMesh, faces: list[tuple[int, int, int]], tensors: np.ndarray) -> sp.csr_matrix:
    """∫_Γ N_i D N_j dA over element faces, for a 3 × 3 tensor D per face.

    Parameters
    ----------
    mesh
        The mesh.
    faces
        (element, axis, side) per face: the face of the unit cube where local
        coordinate ``axis`` equals ``side`` (0 or 1).
    tensors
        (n_faces, 3, 3) the tensor D on each face (e.g. k_N n n + k_T (I - n n)).

    Returns
    -------
    scipy.sparse.csr_matrix
    """
    ref = mesh.reference
    rows, cols, vals = [], [], []
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    h = mesh.element_size_m
    for axis in range(3):
        for side in range(2):
            sel = np.flatnonzero((faces[:, 1] == axis) & (faces[:, 2] == side))
            if sel.size == 0:
                continue
            fm = ref.face_mass(axis, side)
            el = faces[sel, 0]
            others = [d for d in range(3) if d != axis]
            area = h[el][:, others[0]] * h[el][:, others[1]]
            nodes = mesh.element_nodes[el]
            # block (i, j) = area fm[i, j] D
            blk = area[:, None, None, None, None] * fm[None, :, :, None, None] * tensors[sel][:, None, None]
            r = 3 * nodes[:, :, None, None, None] + np.arange(3)[None, None, None, :, None]
            c = 3 * nodes[:, None, :, None, None] + np.arange(3)[None, None, None, None, :]
            r = np.broadcast_to(r, blk.shape)
            c = np.broadcast_to(c, blk.shape)
            keep = blk != 0.0
            rows.append(r[keep])
            cols.append(c[keep])
            vals.append(blk[keep])
    n = mesh.n_dofs
    if not rows:
        return sp.csr_matrix((n, n))
    return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
