"""Free vibration of a thin (Kirchhoff) rectangular plate by the Ritz method.

The deflection is a sum of products of 1-D functions, w(x, y) = Σ X_m(x) Y_n(y) c_mn.

- ``"free"`` (default for a floating slab): Legendre polynomials, which start
  with the rigid-body functions 1 and √3(2ξ − 1), so bounce, pitch and roll
  are exactly in the basis. Free edges are natural boundary conditions, and
  a complete polynomial basis converges exponentially: the first free
  square-plate frequencies reach Leissa's values to 5 digits with 10 × 10 terms.
- ``"free_beam"``: products of free-free beam modes (the classical choice).
  They satisfy w'' = 0 at the edges rather than the plate's
  w_xx + ν w_yy = 0, so they converge slowly from above (+0.3 % on the second
  square-plate mode with 16 × 16 terms). Kept for comparison.
- ``"simply_supported"``: sines; the Ritz solution is then exact (verification).

Energies, with D = E h³ / (12 (1 − ν²)):

    U = D/2 ∫∫ (w_xx² + w_yy² + 2ν w_xx w_yy + 2(1 − ν) w_xy²) dA,   T = ρh/2 ∫∫ ẇ² dA

Separable bases make every integral a product of 1-D integrals, evaluated
by Gauss–Legendre quadrature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
from numpy.polynomial import legendre
from scipy.optimize import brentq

BASES = ("free", "free_beam", "simply_supported")


@lru_cache(maxsize=8)
def free_free_roots(n: int) -> np.ndarray:
    """The first ``n`` positive roots λ of cos λ cosh λ = 1 (4.7300, 7.8532, 10.9956, ...)."""
    roots = []
    for j in range(1, n + 1):
        guess = (j + 0.5) * math.pi
        f = lambda lam: math.cos(lam) - 1.0 / math.cosh(lam)  # noqa: E731 (same roots, no overflow)
        roots.append(brentq(f, guess - 0.5, guess + 0.5, xtol=1e-14))
    return np.array(roots)


def beam_functions(kind: str, n: int, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Basis functions on ξ ∈ [0, 1] and their first two ξ-derivatives, each (n, len(ξ)).

    ``kind="free"``: √(2j + 1) P_j(2ξ − 1) (Legendre). ``kind="free_beam"``: 1,
    √3(2ξ − 1), then the free-free modes cosh λξ + cos λξ − σ(sinh λξ + sin λξ),
    written with decaying exponentials so that high orders keep their precision.
    ``kind="simply_supported"``: √2 sin(jπξ). All have ∫₀¹ φ² dξ = 1.
    """
    xi = np.asarray(xi, dtype=float)
    phi = np.empty((n, xi.size))
    d1 = np.empty_like(phi)
    d2 = np.empty_like(phi)
    if kind == "free":
        t = 2.0 * xi - 1.0
        for j in range(n):
            c = np.zeros(j + 1)
            c[j] = math.sqrt(2 * j + 1)
            phi[j] = legendre.legval(t, c)
            d1[j] = 2.0 * legendre.legval(t, legendre.legder(c)) if j >= 1 else 0.0
            d2[j] = 4.0 * legendre.legval(t, legendre.legder(c, 2)) if j >= 2 else 0.0
        return phi, d1, d2
    if kind == "simply_supported":
        for j in range(n):
            k = (j + 1) * math.pi
            phi[j] = math.sqrt(2) * np.sin(k * xi)
            d1[j] = math.sqrt(2) * k * np.cos(k * xi)
            d2[j] = -math.sqrt(2) * k * k * np.sin(k * xi)
        return phi, d1, d2
    if kind != "free_beam":
        raise ValueError(f"basis must be one of {BASES}, got {kind!r}")
    phi[0], d1[0], d2[0] = 1.0, 0.0, 0.0
    if n > 1:
        s3 = math.sqrt(3.0)
        phi[1], d1[1], d2[1] = s3 * (2 * xi - 1), 2 * s3, 0.0
    lams = free_free_roots(max(n - 2, 0))
    for j in range(2, n):
        lam = lams[j - 2]
        den = math.sinh(lam) - math.sin(lam)
        one_minus_sigma = (-math.exp(-lam) - math.sin(lam) + math.cos(lam)) / den
        sigma = 1.0 - one_minus_sigma
        z = lam * xi
        grow = 0.5 * one_minus_sigma * np.exp(z)
        decay = 0.5 * (1.0 + sigma) * np.exp(-z)
        c, s = np.cos(z), np.sin(z)
        phi[j] = grow + decay + c - sigma * s
        d1[j] = lam * (grow - decay - s - sigma * c)
        d2[j] = lam * lam * (grow + decay - c + sigma * s)
    return phi, d1, d2


@dataclass(frozen=True)
class PlateModes:
    """Mass-normalised modes of a rectangular plate on 0 ≤ x ≤ a, 0 ≤ y ≤ b.

    Attributes
    ----------
    length_m, width_m, thickness_m : float
        a, b, h [m].
    basis : str
        One of :data:`BASES`.
    omega_rad_s : ndarray (n_modes,)
        Natural frequencies [rad/s], ascending; rigid-body modes are exactly 0.
    coefficients : ndarray (n_x, n_y, n_modes)
        Ritz coefficients c_mn of each mode (mass-normalised: ∫ρh w² dA = 1 kg).
    n_rigid : int
        Number of rigid-body modes at the start (3 for a free plate: bounce, pitch, roll).
    """

    length_m: float
    width_m: float
    thickness_m: float
    basis: str
    omega_rad_s: np.ndarray
    coefficients: np.ndarray
    n_rigid: int

    @property
    def n_modes(self) -> int:
        return int(self.omega_rad_s.size)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2 * math.pi)

    def evaluate(self, x_m, y_m, derivative: str = "") -> np.ndarray:
        """Mode shapes at points (x_m[i], y_m[i]) in plate coordinates: array (n_points, n_modes).

        ``derivative`` "" gives w, "y" gives ∂w/∂y [1/m], "x" gives ∂w/∂x.
        """
        x = np.atleast_1d(np.asarray(x_m, dtype=float))
        y = np.broadcast_to(np.atleast_1d(np.asarray(y_m, dtype=float)), x.shape)
        nx, ny, _ = self.coefficients.shape
        fx, dfx, _ = beam_functions(self.basis, nx, x / self.length_m)
        fy, dfy, _ = beam_functions(self.basis, ny, y / self.width_m)
        if derivative == "x":
            fx = dfx / self.length_m
        elif derivative == "y":
            fy = dfy / self.width_m
        elif derivative != "":
            raise ValueError(f"derivative must be '', 'x' or 'y', got {derivative!r}")
        # w(p) = Σ_mn fx[m, p] fy[n, p] c[m, n, k]
        return np.einsum("mp,np,mnk->pk", fx, fy, self.coefficients, optimize=True)


def _integrals(kind: str, n: int, length: float, n_gauss: int):
    """1-D integrals over [0, length] of products of basis functions and their derivatives."""
    g, wts = np.polynomial.legendre.leggauss(n_gauss)
    xi = 0.5 * (g + 1.0)
    w = 0.5 * wts
    f, d1, d2 = beam_functions(kind, n, xi)
    d1 = d1 / length
    d2 = d2 / length**2
    e00 = (f * w) @ f.T * length
    e11 = (d1 * w) @ d1.T * length
    e22 = (d2 * w) @ d2.T * length
    e20 = (d2 * w) @ f.T * length  # ∫ φ_i'' φ_j
    return e00, e11, e22, e20


def _eigh_by_width_parity(stiffness, mass, n_x: int, n_y: int):
    """The generalised eigenpairs, solved separately for the functions even and odd about y = b/2.

    In all three bases function n across the width has parity (−1)^n about the centre line,
    so the plate couples only functions of equal parity and every mode is exactly symmetric
    or antisymmetric. One solve over both sets gives the same modes, but near-coincident
    frequencies of the two families mix there at the level of the solver's accuracy (1e-9);
    solved apart they stay exact, which lets the time loop use the symmetry
    (:func:`fstopt.dynamics.assembly.rail_pair_columns`).
    """
    parity = np.tile(np.arange(n_y) % 2, n_x)  # index (m, n) -> m * n_y + n
    values, vectors = [], []
    for p in (0, 1):
        idx = np.nonzero(parity == p)[0]
        if idx.size == 0:
            continue
        w, v = scipy.linalg.eigh(stiffness[np.ix_(idx, idx)], mass[np.ix_(idx, idx)])
        full = np.zeros((stiffness.shape[0], w.size))
        full[idx] = v
        values.append(w)
        vectors.append(full)
    eigval = np.concatenate(values)
    order = np.argsort(eigval, kind="stable")
    return eigval[order], np.concatenate(vectors, axis=1)[:, order]


def plate_modes(length_m: float, width_m: float, thickness_m: float, density_kg_m3: float, youngs_modulus_pa: float,
                poisson_ratio: float, n_x: int = 16, n_y: int = 6, basis: str = "free",
                max_frequency_hz: float | None = None, n_gauss: int | None = None) -> PlateModes:
    """Modes of a rectangular Kirchhoff plate by the Ritz method.

    Parameters
    ----------
    length_m, width_m, thickness_m : float
        a (along x), b (along y), h [m].
    density_kg_m3, youngs_modulus_pa, poisson_ratio : float
        ρ [kg/m³], E [Pa], ν [-].
    n_x, n_y : int
        Beam functions along x and y.
    basis : str
        "free" (free edges: a floating slab), "free_beam" or "simply_supported".
    max_frequency_hz : float, optional
        Keep only modes up to this frequency (rigid modes always kept).
    n_gauss : int, optional
        Quadrature points per direction; default enough for the highest function.

    Returns
    -------
    PlateModes
    """
    if basis not in BASES:
        raise ValueError(f"basis must be one of {BASES}, got {basis!r}")
    rigidity = youngs_modulus_pa * thickness_m**3 / (12.0 * (1.0 - poisson_ratio**2))
    areal_mass = density_kg_m3 * thickness_m
    ng = n_gauss or int(4 * max(n_x, n_y) + 40)
    ax = _integrals(basis, n_x, length_m, ng)
    ay = _integrals(basis, n_y, width_m, ng)
    ex00, ex11, ex22, ex20 = ax
    ey00, ey11, ey22, ey20 = ay
    nu = poisson_ratio
    # index (m, n) -> m * n_y + n; np.kron(A_x, A_y) follows that order
    stiffness = rigidity * (
        np.kron(ex22, ey00) + np.kron(ex00, ey22)
        + nu * (np.kron(ex20, ey20.T) + np.kron(ex20.T, ey20))
        + 2.0 * (1.0 - nu) * np.kron(ex11, ey11)
    )
    mass = areal_mass * np.kron(ex00, ey00)
    stiffness = 0.5 * (stiffness + stiffness.T)
    mass = 0.5 * (mass + mass.T)
    eigval, eigvec = _eigh_by_width_parity(stiffness, mass, n_x, n_y)
    n_rigid = 0 if basis == "simply_supported" else 3
    if n_rigid:
        # The null space is spanned exactly by 1, x and y (functions 0 and 1 in
        # each direction, identical in both free bases): put the exact rigid modes in, mass-normalised, so that bounce,
        # pitch and roll are clean and their frequency is exactly 0.
        rigid = np.zeros((n_x * n_y, 3))
        total = areal_mass * length_m * width_m
        rigid[0 * n_y + 0, 0] = 1.0 / math.sqrt(total)  # bounce
        rigid[1 * n_y + 0, 1] = 1.0 / math.sqrt(total)  # pitch: √3(2ξ−1) has mean square 1
        rigid[0 * n_y + 1, 2] = 1.0 / math.sqrt(total)  # roll
        eigvec = np.concatenate([rigid, eigvec[:, 3:]], axis=1)
        eigval = np.concatenate([np.zeros(3), eigval[3:]])
    eigval = np.maximum(eigval, 0.0)
    omega = np.sqrt(eigval)
    if max_frequency_hz is not None:
        keep = (omega <= 2 * math.pi * max_frequency_hz) | (np.arange(omega.size) < n_rigid)
        omega, eigvec = omega[keep], eigvec[:, keep]
    coeffs = eigvec.reshape(n_x, n_y, -1)
    return PlateModes(float(length_m), float(width_m), float(thickness_m), basis, omega, coeffs, n_rigid)
