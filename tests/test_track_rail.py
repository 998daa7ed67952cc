"""Modal rail: frequencies, sine transforms, and the static deflection on discrete fasteners."""

import math

import numpy as np
import pytest
import scipy.sparse.linalg as spl

from fstopt.config.track import Track
from fstopt.track.dst import adjoint_pair, fold, fold_tables, forward_pair, sine_plan, unfold_add
from fstopt.track.model import build_track
from fstopt.track.rail import default_mode_count, euler_modes, rail_modes, timoshenko_modes

E, I, RHO, A, G, KAPPA = 2.1e11, 3.217e-5, 7850.0, 7.745e-3, 7.7e10, 0.4


def timoshenko_frequency_equation(k):
    """Lower root ω of the simply supported Timoshenko beam at wavenumber k (Timoshenko 1921 form).

    ρI ρA/(κGA) ω⁴ − (ρA + ρI k² + ρA EI k²/(κGA)) ω² + EI k⁴ = 0, from eliminating ψ.
    """
    a = RHO * I * RHO * A / (KAPPA * G * A)
    b = -(RHO * A + RHO * I * k**2 + RHO * A * E * I * k**2 / (KAPPA * G * A))
    c = E * I * k**4
    roots = np.roots([a, b, c])
    return math.sqrt(min(r.real for r in roots if r.real > 0))


def test_euler_frequencies_are_the_closed_form():
    m = euler_modes(E * I, RHO * A, 30.0, 5)
    k = np.arange(1, 6) * math.pi / 30.0
    assert np.allclose(m.omega_rad_s, k**2 * math.sqrt(E * I / (RHO * A)), rtol=1e-12)


def test_timoshenko_frequencies_and_static_flexibility():
    L = 12.0
    m = timoshenko_modes(E * I, KAPPA * G * A, RHO * A, RHO * I, L, 60)
    for i in (0, 9, 29, 59):
        k = (i + 1) * math.pi / L
        assert m.omega_rad_s[i] == pytest.approx(timoshenko_frequency_equation(k), rel=1e-9)
        # static flexibility of the mode: bending plus shear (per unit modal force on sin(kx))
        assert 1.0 / m.modal_stiffness[i] == pytest.approx((1 / (E * I * k**4) + 1 / (KAPPA * G * A * k**2)) * 2 / L,
                                                           rel=1e-12)
    # slender limit: a long beam's first mode approaches Euler's
    long = timoshenko_modes(E * I, KAPPA * G * A, RHO * A, RHO * I, 60.0, 1)
    assert long.omega_rad_s[0] == pytest.approx((math.pi / 60.0) ** 2 * math.sqrt(E * I / (RHO * A)), rel=1e-4)


def test_pinned_pinned_frequencies_match_reference():
    # REFERENCE §3: pinned-pinned for d = 0.6 m is about 1.4 kHz (Euler), 1.1 kHz (Timoshenko)
    track = Track(preset="seed_fst")
    eu = rail_modes(track.rail, 0.6, 1, "vertical", "euler")
    ti = rail_modes(track.rail, 0.6, 1, "vertical", "timoshenko")
    assert eu.frequency_hz[0] == pytest.approx(1.4e3, rel=0.05)
    assert ti.frequency_hz[0] == pytest.approx(1.1e3, rel=0.05)


@pytest.mark.parametrize("n", [7, 12, 30, 49, 77, 120])
def test_paired_sine_transforms_equal_direct_sums(n):
    rng = np.random.default_rng(n)
    plan = sine_plan(n)
    j = np.arange(n)
    s = np.arange(1, n + 1)
    S = np.sin(np.pi * np.outer(j + 0.5, s) / n)
    f0, f1 = rng.standard_normal(n), rng.standard_normal(n)
    o0, o1 = np.empty(n), np.empty(n)
    buf = np.empty(n, complex)
    adjoint_pair(f0, f1, o0, o1, buf, plan.phase)
    assert np.allclose(o0, S.T @ f0, atol=1e-11) and np.allclose(o1, S.T @ f1, atol=1e-11)
    forward_pair(f0, f1, o0, o1, buf, plan.phase)
    assert np.allclose(o0, S @ f0, atol=1e-11) and np.allclose(o1, S @ f1, atol=1e-11)


def test_folding_reproduces_modes_beyond_the_fastener_count():
    n_f, n_m = 10, 37
    rng = np.random.default_rng(3)
    q = rng.standard_normal(n_m)
    x = (np.arange(n_f) + 0.5) / n_f  # x/L of the fasteners
    direct = np.sin(np.pi * np.outer(x, np.arange(1, n_m + 1))) @ q
    idx, sign = fold_tables(n_m, n_f)
    a = np.empty(n_f)
    fold(q, idx, sign, a)
    folded = np.sin(np.pi * np.outer(x, np.arange(1, n_f + 1))) @ a
    assert np.allclose(folded, direct, atol=1e-12)
    # adjoint: Φᵀ f by unfolding the short transform
    f = rng.standard_normal(n_f)
    b = np.sin(np.pi * np.outer(x, np.arange(1, n_f + 1))).T @ f
    out = np.zeros(n_m)
    unfold_add(b, idx, sign, 1.0, out)
    assert np.allclose(out, np.sin(np.pi * np.outer(x, np.arange(1, n_m + 1))).T @ f, atol=1e-12)


def fe_beam_on_springs(length, fastener_x, k_f, ei, kga, load_x, load, h):
    """Independent reference: exact-stiffness Timoshenko (or Euler, kga=None) beam elements, pinned ends."""
    n = int(round(length / h)) + 1
    phi = 12 * ei / (kga * h * h) if kga else 0.0
    c = ei / ((1 + phi) * h**3)
    ke = c * np.array([[12, 6 * h, -12, 6 * h], [6 * h, (4 + phi) * h * h, -6 * h, (2 - phi) * h * h],
                       [-12, -6 * h, 12, -6 * h], [6 * h, (2 - phi) * h * h, -6 * h, (4 + phi) * h * h]])
    K = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += ke
    for x in fastener_x:
        i = int(round(x / h))
        K[2 * i, 2 * i] += k_f
    F = np.zeros(2 * n)
    F[2 * int(round(load_x / h))] = load
    free = [i for i in range(2 * n) if i not in (0, 2 * (n - 1))]
    u = np.zeros(2 * n)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
    return u[0::2][int(round(load_x / h))]


def model_static_deflection(theory, n_modes, length=30.0):
    track = Track(preset="seed_fst", support="rigid", rail={"theory": theory}, rail_count=1)
    tm = build_track(track, length, n_modes)
    _, _, K = tm.matrices()
    x = tm.fastener_x_m[tm.n_fasteners // 2] + 0.5 * tm.spacing_m  # mid-span between fasteners
    z = tm.vertical.shape([x])[0]
    q = spl.spsolve(K.tocsc(), z * 1e5)
    return float(z @ q), tm, track, x


@pytest.mark.parametrize("theory", ["euler", "timoshenko"])
def test_static_deflection_converges_to_an_independent_beam_on_discrete_springs(theory):
    w, tm, track, x = model_static_deflection(theory, 50)
    ei = track.rail.youngs_modulus * track.rail.second_moment_vertical
    kga = track.rail.shear_factor * track.rail.shear_modulus * track.rail.area if theory == "timoshenko" else None
    ref = fe_beam_on_springs(tm.rail_length_m, tm.fastener_x_m, track.fastener.stiffness, ei, kga, x, 1e5,
                             tm.spacing_m / 8)
    n_f = tm.n_fasteners
    errors = []
    for factor in (1.0, 1.5, 2.0, 3.0):
        w, *_ = model_static_deflection(theory, int(round(factor * n_f)))
        errors.append(abs(w - ref) / ref)
    assert all(a > b for a, b in zip(errors, errors[1:])), errors  # converges
    # REFERENCE §3 for Euler: < 0.5 % at 2L/d; the Timoshenko shear term converges as 1/N
    assert errors[2] < (0.005 if theory == "euler" else 0.02), errors
    assert errors[3] < (0.001 if theory == "euler" else 0.01), errors


def test_static_deflection_is_close_to_zimmermann():
    w, tm, track, _ = model_static_deflection("euler", 3 * 50)
    k = track.fastener.stiffness / tm.spacing_m
    ei = track.rail.youngs_modulus * track.rail.second_moment_vertical
    beta = (k / (4 * ei)) ** 0.25
    # discrete supports vs the continuous Winkler foundation: within a few per cent
    assert w == pytest.approx(1e5 * beta / (2 * k), rel=0.03)


def test_default_mode_count_is_two_per_fastener_spacing():
    assert default_mode_count(59.5, 0.595) == 200
    assert default_mode_count(60.0, 0.6) == 200
