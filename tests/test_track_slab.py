"""Kirchhoff plate modes and the Table 2 floating slab on its steel springs."""

import math
import warnings

import numpy as np
import pytest
import scipy.linalg

from fstopt.config.track import Slab, Track
from fstopt.track.layout import spring_layout
from fstopt.track.plate import plate_modes
from fstopt.track.slab import rigid_slab_frequency_hz, slab_modes

E, NU, H, RHO = 2.0e11, 0.3, 0.01, 7800.0
D = E * H**3 / (12 * (1 - NU**2))


def test_simply_supported_plate_is_exact():
    a, b = 1.3, 0.8
    modes = plate_modes(a, b, H, RHO, E, NU, 6, 6, basis="simply_supported")
    exact = sorted(math.pi**2 * (m * m / a**2 + n * n / b**2) * math.sqrt(D / (RHO * H))
                   for m in range(1, 7) for n in range(1, 7))
    assert np.allclose(modes.omega_rad_s[:10], exact[:10], rtol=1e-10)


def test_free_square_plate_matches_leissa():
    # Leissa (1969), Vibration of Plates, free square plate, ν = 0.3: λ = ω a² √(ρh/D)
    published = [13.468, 19.596, 24.270, 34.801, 34.801, 61.093]
    modes = plate_modes(1.0, 1.0, H, RHO, E, NU, 12, 12, basis="free")
    lam = modes.omega_rad_s * math.sqrt(RHO * H / D)
    assert modes.n_rigid == 3 and np.all(lam[:3] == 0.0)
    assert np.allclose(lam[3:9], published, rtol=3e-4)


def test_free_plate_modes_are_mass_normalised_and_rigid_modes_are_rigid():
    modes = plate_modes(2.0, 1.0, 0.1, 2500.0, 3e10, 0.2, 10, 6, basis="free")
    g, gw = np.polynomial.legendre.leggauss(40)
    xs, ys = (g + 1.0), 0.5 * (g + 1.0)  # nodes on [0, 2] and [0, 1]
    x, y = np.meshgrid(xs, ys, indexing="ij")
    w = modes.evaluate(x.ravel(), y.ravel()).reshape(40, 40, -1)
    wt = np.outer(gw * 1.0, gw * 0.5)  # Jacobians 2/2 and 1/2
    gram = np.einsum("xyi,xyj,xy->ij", w, w, wt) * 2500.0 * 0.1  # ∫ ρh φ_i φ_j dA
    assert np.allclose(gram[:8, :8], np.eye(8), atol=1e-9)
    bounce = w[..., 0]
    assert np.allclose(bounce, bounce.mean(), rtol=1e-12)


@pytest.mark.parametrize("basis", ["free", "free_beam", "simply_supported"])
def test_plate_modes_are_exactly_symmetric_or_antisymmetric_across_the_width(basis):
    """A rectangular plate is symmetric about y = b/2, so each mode is even or odd in y − b/2 (the loop
    relies on it); and each mode's frequency is its Rayleigh quotient, from the plate energies
    integrated independently (finite-difference curvatures on a Gauss grid)."""
    a, b = 25.0, 3.3
    modes = plate_modes(a, b, 0.45, 2500.0, 3.25e10, 0.2, 16, 6, basis=basis)
    rng = np.random.default_rng(3)
    x = rng.uniform(0, a, 50)
    y = rng.uniform(0, b / 2, 50)
    w = modes.evaluate(x, y)
    w_mirror = modes.evaluate(x, b - y)
    scale = np.abs(w).max()
    even = np.all(np.abs(w - w_mirror) < 1e-12 * scale, axis=0)
    odd = np.all(np.abs(w + w_mirror) < 1e-12 * scale, axis=0)
    assert np.all(even ^ odd)
    # ω² = U/T of the mode: ∫ D (w_xx² + w_yy² + 2ν w_xx w_yy + 2(1 − ν) w_xy²) dA / ∫ ρh w² dA
    g, gw = np.polynomial.legendre.leggauss(60)
    xs, ys = 0.5 * a * (g + 1), 0.5 * b * (g + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    wt = np.outer(gw, gw) * (a * b / 4)
    k = 6
    h = 1e-4
    f = lambda dx, dy: modes.evaluate((X + dx).ravel(), (Y + dy).ravel())[:, 3:3 + k].reshape(60, 60, k)  # noqa: E731
    w0 = f(0, 0)
    wxx = (f(h, 0) - 2 * w0 + f(-h, 0)) / h**2
    wyy = (f(0, h) - 2 * w0 + f(0, -h)) / h**2
    wxy = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
    rigidity = 3.25e10 * 0.45**3 / (12 * (1 - 0.2**2))
    energy = rigidity * np.einsum("xyk,xy->k", wxx**2 + wyy**2 + 2 * 0.2 * wxx * wyy + 2 * 0.8 * wxy**2, wt)
    kinetic = 2500.0 * 0.45 * np.einsum("xyk,xy->k", w0**2, wt)
    assert np.allclose(energy / kinetic, modes.omega_rad_s[3:3 + k] ** 2, rtol=1e-4)


def beam_on_springs_frequencies(slab, n_elem=300, stiff_factor=1.0):
    """Independent reference: Euler FE beam (the slab as a beam of EI = E b h³/12) on the discrete springs."""
    L, b, h = slab.length, slab.width, slab.thickness
    ei = slab.youngs_modulus * b * h**3 / 12 * stiff_factor
    m = slab.density * b * h
    le = L / n_elem
    n = n_elem + 1
    K = np.zeros((2 * n, 2 * n))
    M = np.zeros((2 * n, 2 * n))
    ke = ei / le**3 * np.array([[12, 6 * le, -12, 6 * le], [6 * le, 4 * le**2, -6 * le, 2 * le**2],
                                [-12, -6 * le, 12, -6 * le], [6 * le, 2 * le**2, -6 * le, 4 * le**2]])
    me = m * le / 420 * np.array([[156, 22 * le, 54, -13 * le], [22 * le, 4 * le**2, 13 * le, -3 * le**2],
                                  [54, 13 * le, 156, -22 * le], [-13 * le, -3 * le**2, -22 * le, 4 * le**2]])
    for e in range(n_elem):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += ke
        M[i, i] += me
    bearing = slab.bearing
    for x in spring_layout(1, L, bearing.spacing, bearing.per_section, bearing.lateral_semi_span)["x_m"]:
        e = min(int(x / le), n_elem - 1)
        s = (x - e * le) / le
        shape = np.array([1 - 3 * s**2 + 2 * s**3, le * (s - 2 * s**2 + s**3), 3 * s**2 - 2 * s**3, le * (s**3 - s**2)])
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += bearing.stiffness * np.outer(shape, shape)
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, 4])
    return np.sqrt(w2) / (2 * math.pi)


def test_table2_slab_frequency_from_the_model_eigenvalues():
    slab = Track(preset="seed_fst").slab
    # a stiff slab is a rigid mass on 22 × 2 springs: 8.17 Hz (REFERENCE §1), seed "about 8.2 Hz"
    stiff = Slab.model_validate({**slab.model_dump(exclude={"preset"}), "youngs_modulus": 100 * slab.youngs_modulus})
    f_stiff = slab_modes(stiff).natural_frequencies_hz()
    assert rigid_slab_frequency_hz(slab) == pytest.approx(8.168, abs=0.002)
    assert f_stiff[0] == pytest.approx(math.sqrt(44 * 6.6e6 / 110250.0) / (2 * math.pi), rel=2e-3)
    assert f_stiff[0] == pytest.approx(8.2, rel=0.01)
    # the real slab: bounce couples with the first symmetric bending mode (springs reach the slab ends);
    # the model's lowest modes agree with an independent beam-on-springs FE model
    f = slab_modes(slab).natural_frequencies_hz()
    ref = beam_on_springs_frequencies(slab)
    assert np.allclose(f[:3], ref[:3], rtol=0.005), (f[:5], ref)
    assert f[0] == pytest.approx(8.2, rel=0.03)


def test_slab_lateral_rigid_body_frequency():
    slab = Track(preset="seed_fst").slab
    lat = slab_modes(slab).lateral_frequencies_hz()
    assert lat[0] == pytest.approx(math.sqrt(44 * slab.bearing.lateral_stiffness / slab.mass) / (2 * math.pi), rel=0.02)


def test_printed_spring_damping_is_flagged_as_a_probable_misprint():
    raw = Track(preset="seed_fst").slab.model_dump(exclude={"preset"})
    raw["bearing"]["damping"] = 4.9e6  # as printed in Table 2 (MN·s/m)
    with pytest.warns(UserWarning, match="damping ratio of 19"):
        Slab.model_validate(raw)
    raw["bearing"]["damping"] = 4.9e4
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Slab.model_validate(raw)


def test_springs_outside_the_slab_are_refused():
    raw = Track(preset="seed_fst").slab.model_dump(exclude={"preset"})
    raw["bearing"]["lateral_semi_span"] = 2.5
    with pytest.raises(ValueError, match="lateral_semi_span"):
        Slab.model_validate(raw)
