"""Zhai's explicit two-step integration method and its stability limit.

The scheme (Zhai 1996, Int. J. Numer. Meth. Eng. 39:4199-4214), for
M a + C v + K x = f(x, v, t):

    x_{n+1} = x_n + v_n Δt + (1/2 + ψ) a_n Δt² − ψ a_{n−1} Δt²
    v_{n+1} = v_n + (1 + φ) a_n Δt − φ a_{n−1} Δt
    a_{n+1} from the equations of motion at (x_{n+1}, v_{n+1}, t_{n+1})

The first step uses ψ = φ = 0 (there is no a_{−1}). Explicit: no matrix is
ever factorised, which is what makes a step cheap for thousands of modal
coordinates and a nonlinear contact. Second order; with ψ = φ = 0.5 it has no
numerical dissipation on an undamped oscillator, and it is stable for
Ω = ω Δt below a limit that damping lowers (the velocity is explicit):
:func:`stability_limit`.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numba import njit


def amplification_matrix(omega_dt: float, damping_ratio: float, psi: float = 0.5, phi: float = 0.5) -> np.ndarray:
    """One-step amplification matrix of the scheme on x'' + 2ξω x' + ω² x = 0.

    The state is (x_n, v_n Δt, a_{n−1} Δt²), made dimensionless with Δt, so
    the matrix depends on Ω = ω Δt and ξ only.

    Parameters
    ----------
    omega_dt : float
        Ω = ω Δt [-].
    damping_ratio : float
        ξ [-].
    psi, phi : float
        The scheme's free parameters.

    Returns
    -------
    ndarray (3, 3)
    """
    w = float(omega_dt)
    # a_n Δt² as a row acting on the state (x, vΔt, a_{n-1}Δt²)
    acc = np.array([-w * w, -2.0 * damping_ratio * w, 0.0])
    prev = np.array([0.0, 0.0, 1.0])
    out = np.empty((3, 3))
    out[0] = np.array([1.0, 1.0, 0.0]) + (0.5 + psi) * acc - psi * prev
    out[1] = np.array([0.0, 1.0, 0.0]) + (1.0 + phi) * acc - phi * prev
    out[2] = acc
    return out


def spectral_radius(omega_dt: float, damping_ratio: float, psi: float = 0.5, phi: float = 0.5) -> float:
    """Largest |eigenvalue| of :func:`amplification_matrix`: > 1 means the step grows."""
    return float(np.max(np.abs(np.linalg.eigvals(amplification_matrix(omega_dt, damping_ratio, psi, phi)))))


@lru_cache(maxsize=256)
def _limit_cached(xi: float, psi: float, phi: float) -> float:
    lo, hi = 1e-6, 4.0
    if spectral_radius(hi, xi, psi, phi) <= 1.0 + 1e-12:
        return hi
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if spectral_radius(mid, xi, psi, phi) <= 1.0 + 1e-12:
            lo = mid
        else:
            hi = mid
    return lo


def stability_limit(damping_ratio: float, psi: float = 0.5, phi: float = 0.5) -> float:
    """The largest stable Ω = ω Δt for a mode of damping ratio ξ.

    Found by bisection on the spectral radius of the amplification matrix
    (the stable set is the interval [0, Ω_lim]). For ψ = φ = 0.5: 2.000 at
    ξ = 0, 1.810 at 0.05, 1.354 at 0.2, 0.828 at 0.5.

    Parameters
    ----------
    damping_ratio : float
        ξ ≥ 0 [-] (values above 1, overdamped modes, are allowed).
    psi, phi : float
        The scheme's free parameters.

    Returns
    -------
    float
        Ω_lim [-].
    """
    xi = float(damping_ratio)
    if xi < 0 or not np.isfinite(xi):
        raise ValueError(f"damping ratio must be finite and ≥ 0, got {damping_ratio!r}")
    # Rounded key: the limit is smooth in ξ, and caching keeps the check cheap.
    return _limit_cached(round(xi, 6), float(psi), float(phi))


@lru_cache(maxsize=8)
def _limit_table(psi: float, phi: float):
    xi = np.concatenate([np.linspace(0.0, 1.0, 201), np.linspace(1.02, 20.0, 120)])
    return xi, _limits_bisected(np.round(xi, 6), psi, phi)


def _limits_bisected(xi: np.ndarray, psi: float, phi: float) -> np.ndarray:
    """:func:`_limit_cached` for many ξ at once: the same bisection, one batched eigenvalue call per step
    (a table of 321 limits took 4 s one by one, in every new process)."""
    xi = np.asarray(xi, dtype=float)

    def stable(w):
        acc = np.zeros(w.shape + (3,))
        acc[:, 0] = -w * w
        acc[:, 1] = -2.0 * xi * w
        amp = np.empty(w.shape + (3, 3))
        amp[:, 0] = np.array([1.0, 1.0, 0.0]) + (0.5 + psi) * acc - psi * np.array([0.0, 0.0, 1.0])
        amp[:, 1] = np.array([0.0, 1.0, 0.0]) + (1.0 + phi) * acc - phi * np.array([0.0, 0.0, 1.0])
        amp[:, 2] = acc
        return np.max(np.abs(np.linalg.eigvals(amp)), axis=-1) <= 1.0 + 1e-12

    lo = np.full(xi.shape, 1e-6)
    hi = np.full(xi.shape, 4.0)
    done = stable(hi)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        ok = stable(mid)
        lo = np.where(ok, mid, lo)
        hi = np.where(ok, hi, mid)
    return np.where(done, 4.0, lo)


def stability_limits(damping_ratio, psi: float = 0.5, phi: float = 0.5) -> np.ndarray:
    """Vectorised :func:`stability_limit` by interpolation in a table (≤ 1e-4 relative; conservative beyond ξ = 20)."""
    xi = np.asarray(damping_ratio, dtype=float)
    if np.any(xi < 0) or not np.all(np.isfinite(xi)):
        raise ValueError("damping ratios must be finite and ≥ 0")
    grid, lim = _limit_table(float(psi), float(phi))
    out = np.interp(xi, grid, lim)
    big = xi > grid[-1]
    # beyond the table the limit falls like 1/ξ (damping-dominated step), a safe extrapolation
    out[big] = lim[-1] * grid[-1] / xi[big]
    return out


def largest_stable_step(omega_rad_s, damping_ratio, psi: float = 0.5, phi: float = 0.5) -> tuple[float, int]:
    """The largest Δt [s] stable for every mode given, and the index of the mode that sets it.

    Parameters
    ----------
    omega_rad_s : array_like
        Natural circular frequencies ω_k [rad/s] (undamped).
    damping_ratio : array_like
        Their modal damping ratios ξ_k [-].

    Returns
    -------
    (float, int)
        min_k Ω_lim(ξ_k)/ω_k and the arg-min k.
    """
    omega = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    xi = np.broadcast_to(np.atleast_1d(np.asarray(damping_ratio, dtype=float)), omega.shape)
    steps = np.full(omega.shape, np.inf)
    for k in range(omega.size):
        if omega[k] > 0:
            steps[k] = stability_limit(xi[k], psi, phi) / omega[k]
    k = int(np.argmin(steps))
    return float(steps[k]), k


@njit(cache=True)
def zhai_predict(x, v, a, a_prev, dt, psi, phi):
    """Advance displacement and velocity in place from the accelerations a_n and a_{n−1}.

    Pass ψ = φ = 0 on the first step. The caller then computes a_{n+1}.
    """
    c_x1 = (0.5 + psi) * dt * dt
    c_x2 = psi * dt * dt
    c_v1 = (1.0 + phi) * dt
    c_v2 = phi * dt
    for i in range(x.size):
        x[i] += v[i] * dt + c_x1 * a[i] - c_x2 * a_prev[i]
        v[i] += c_v1 * a[i] - c_v2 * a_prev[i]


def integrate_linear(mass, damping, stiffness, force, x0, v0, dt: float, n_steps: int, psi: float = 0.5, phi: float = 0.5):
    """Integrate M a + C v + K x = f(t, x, v) with the Zhai method (small systems).

    A plain reference integrator for verification and small models; the
    train-track loop uses the same update (:func:`zhai_predict`) in compiled code.

    Parameters
    ----------
    mass, damping, stiffness : array_like (n, n)
        Constant matrices.
    force : callable or None
        ``force(t, x, v) -> (n,)`` external force; None for free vibration.
    x0, v0 : array_like (n,)
        Initial displacement and velocity.
    dt : float
        Time step [s].
    n_steps : int
        Number of steps.
    psi, phi : float
        The scheme's parameters (0.5, 0.5 by default).

    Returns
    -------
    t, x, v, a : ndarrays
        Times (n_steps + 1,) and states (n_steps + 1, n).
    """
    m = np.atleast_2d(np.asarray(mass, dtype=float))
    c = np.atleast_2d(np.asarray(damping, dtype=float))
    k = np.atleast_2d(np.asarray(stiffness, dtype=float))
    minv = np.linalg.inv(m)
    n = m.shape[0]

    def accel(t, xs, vs):
        f = np.zeros(n) if force is None else np.asarray(force(t, xs, vs), dtype=float)
        return minv @ (f - c @ vs - k @ xs)

    xs = np.array(x0, dtype=float).reshape(n)
    vs = np.array(v0, dtype=float).reshape(n)
    out_x = np.empty((n_steps + 1, n))
    out_v = np.empty((n_steps + 1, n))
    out_a = np.empty((n_steps + 1, n))
    a = accel(0.0, xs, vs)
    a_prev = np.zeros(n)
    out_x[0], out_v[0], out_a[0] = xs, vs, a
    for step in range(n_steps):
        p, f = (0.0, 0.0) if step == 0 else (psi, phi)
        zhai_predict(xs, vs, a, a_prev, dt, p, f)
        a_prev = a
        a = accel((step + 1) * dt, xs, vs)
        out_x[step + 1], out_v[step + 1], out_a[step + 1] = xs, vs, a
    return np.arange(n_steps + 1) * dt, out_x, out_v, out_a
