"""The time-step check before a run: Δt against the stiffest and the most damped modes.

The explicit Zhai scheme is stable for a mode (ω, ξ) when Ω = ω Δt stays
below Ω_lim(ξ) (:func:`fstopt.dynamics.zhai.stability_limit`). Two checks,
and the run takes the stricter:

1. The stiffest part of the model is the top of the rail's modal ladder.
   Through the fasteners each rail mode k couples only with its aliases
   (modes sharing a sine at every fastener: 2N − k, 2N + k, ...), and for
   those groups the fastener damping is far from proportional: Φᵀ c Φ of an
   aliased pair is c(N/2)[[1, ±1], [±1, 1]], rank one. A per-mode damping
   ratio then overestimates the stable Δt by a few per cent. So each group
   (with the lateral–torsion coupling of the same modes) is checked exactly:
   the spectral radius of the scheme's amplification matrix of that small
   system, bisected on Δt (:func:`group_stable_step`).
2. The whole linearised system (Hertz contact as a spring at a multiple of
   the static load, slabs or blocks, vehicle), mass-scaled,
   A = M^{-1/2} K M^{-1/2}: its largest eigenvalues (all of them when it is
   small, Lanczos otherwise) and its most damped modes (largest eigenvalues
   of M^{-1/2} C M^{-1/2}), each with its Rayleigh damping ratio
   φᵀCφ/(2ωφᵀMφ) and the limit Ω_lim(ξ)/ω.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from ..config.errors import InputError
from .assembly import CoupledSystem, linearised_matrices
from .zhai import stability_limit, stability_limits

DENSE_LIMIT = 1800
#: Margin under the computed limit (see check_time_step).
SAFETY = 0.01


@dataclass(frozen=True)
class StepCheck:
    """Result of the time-step check.

    Attributes
    ----------
    time_step_s : float
        Δt the run will use.
    requested_s : float
        Δt asked for.
    largest_stable_s : float
        The largest stable Δt for the modes checked.
    omega_rad_s, damping_ratio : float
        The limiting mode.
    mode_label : str
        Where that mode lives (the DOF with the largest mass-weighted amplitude).
    highest_frequency_hz : float
        The highest natural frequency found.
    adapted : bool
        Δt was reduced (``on_unstable_step == "adapt"``).
    """

    time_step_s: float
    requested_s: float
    largest_stable_s: float
    omega_rad_s: float
    damping_ratio: float
    mode_label: str
    highest_frequency_hz: float
    adapted: bool


def _scaling(m: sp.csr_matrix) -> sp.csr_matrix:
    """M^{-1/2} for a diagonal mass matrix (the track's always is; the vehicle's too, or a small block)."""
    diag = m.diagonal()
    off = m - sp.diags(diag)
    if off.nnz == 0 or np.max(np.abs(off.data)) <= 1e-12 * np.max(diag):
        return sp.diags(1.0 / np.sqrt(diag)).tocsr()
    dense_rows = np.unique(off.nonzero()[0])
    lo, hi = dense_rows.min(), dense_rows.max() + 1
    block = m[lo:hi, lo:hi].toarray()
    w, v = np.linalg.eigh(block)
    inv_sqrt = (v / np.sqrt(w)) @ v.T
    out = sp.lil_matrix(m.shape)
    out.setdiag(1.0 / np.sqrt(diag))
    out[lo:hi, lo:hi] = inv_sqrt
    return out.tocsr()


def amplification_radius(mass, damping, stiffness, dt: float, psi: float = 0.5, phi: float = 0.5) -> float:
    """Spectral radius of the Zhai step of a small linear system M a + C v + K x = 0 (dense matrices)."""
    m = np.atleast_2d(mass)
    return float(_radii(m[None], np.atleast_2d(damping)[None], np.atleast_2d(stiffness)[None],
                        np.array([float(dt)]), psi, phi)[0])


def _radii(m, c, k, dt, psi, phi):
    """:func:`amplification_radius` of a stack of systems (G, n, n), each at its own Δt (G,)."""
    g, n, _ = m.shape
    minv = np.linalg.inv(m)
    ax = -(minv @ k) * (dt * dt)[:, None, None]
    av = -(minv @ c) * dt[:, None, None]
    eye = np.broadcast_to(np.eye(n), (g, n, n))
    zero = np.zeros((g, n, n))
    acc = np.concatenate([ax, av, zero], axis=2)  # a_n Δt² on the state (x, vΔt, a_{n−1}Δt²)
    prev = np.concatenate([zero, zero, eye], axis=2)
    row_x = np.concatenate([eye, eye, zero], axis=2) + (0.5 + psi) * acc - psi * prev
    row_v = np.concatenate([zero, eye, zero], axis=2) + (1.0 + phi) * acc - phi * prev
    amp = np.concatenate([row_x, row_v, acc], axis=1)
    return np.max(np.abs(np.linalg.eigvals(amp)), axis=-1)


def group_stable_step(mass, damping, stiffness, psi: float = 0.5, phi: float = 0.5, rel_tol: float = 1e-4) -> float:
    """The largest stable Δt of a small linear system, by bisection on :func:`amplification_radius`."""
    return float(group_stable_steps(np.atleast_2d(mass)[None], np.atleast_2d(damping)[None],
                                    np.atleast_2d(stiffness)[None], psi, phi, rel_tol)[0])


def group_stable_steps(mass, damping, stiffness, psi: float = 0.5, phi: float = 0.5,
                       rel_tol: float = 1e-4) -> np.ndarray:
    """:func:`group_stable_step` of a stack of systems (G, n, n) of one size: the same bisection for each,
    one batched eigenvalue call per step (one by one, the rail's alias groups took seconds per run)."""
    m = np.asarray(mass, dtype=float)
    c = np.asarray(damping, dtype=float)
    k = np.asarray(stiffness, dtype=float)
    w2 = np.linalg.eigvals(np.linalg.solve(m, k)).real.max(axis=-1)
    cw = np.linalg.eigvals(np.linalg.solve(m, c)).real.max(axis=-1)
    hi = 2.5 / np.maximum(np.sqrt(np.maximum(w2, 1e-30)), 1e-30)
    hi = np.where(cw > 0, np.minimum(hi, 2.0 / np.where(cw > 0, cw, 1.0)), hi)
    lo = np.zeros_like(hi)
    stable_at_hi = _radii(m, c, k, hi, psi, phi) <= 1.0 + 1e-10
    active = ~stable_at_hi & (hi - lo > rel_tol * hi)
    while np.any(active):
        idx = np.nonzero(active)[0]
        mid = 0.5 * (lo[idx] + hi[idx])
        ok = _radii(m[idx], c[idx], k[idx], mid, psi, phi) <= 1.0 + 1e-10
        lo[idx] = np.where(ok, mid, lo[idx])
        hi[idx] = np.where(ok, hi[idx], mid)
        active[idx] = hi[idx] - lo[idx] > rel_tol * hi[idx]
    return np.where(stable_at_hi, hi, lo)


def rail_group_steps(vertical, n_fasteners: int, fastener, foot_height_m: float = 0.0, lateral=None, torsion=None,
                     psi: float = 0.5, phi: float = 0.5, candidates: int | None = 24,
                     exact_below_s: float | None = None):
    """Largest stable Δt of each mode's alias group of one rail on fasteners (support held fixed).

    Parameters
    ----------
    vertical, lateral, torsion : RailModes
        The rail's modal bases (lateral and torsion optional, same mode count).
    n_fasteners : int
    fastener : FastenerElement
    foot_height_m : float
        Lever of the lateral fastener force about the rail axis.
    candidates : int, optional
        Check exactly only this many groups, those whose per-mode estimate is
        lowest (None: all).
    exact_below_s : float, optional
        Instead, check exactly every group whose estimate is below this Δt.

    Returns
    -------
    ndarray (n_modes,)
        Δt limit of the group each mode belongs to [s].
    """
    from ..track.dst import fold_tables

    nm = vertical.n_modes
    index, sign = fold_tables(nm, n_fasteners)
    norm = np.where(index == n_fasteners - 1, float(n_fasteners), 0.5 * n_fasteners)
    groups: dict[int, list[int]] = {}
    for k in range(nm):
        groups.setdefault(int(index[k]) if index[k] >= 0 else -1 - k, []).append(k)
    # quick per-mode estimate (aliased pairs get twice the fastener damping: rank-one coupling)
    rough = np.full(nm, np.inf)
    paired = np.array([len(groups[int(index[k]) if index[k] >= 0 else -1 - k]) for k in range(nm)])
    for modes, kf, cf in _directions(vertical, lateral, torsion, fastener, foot_height_m):
        mk = modes.modal_mass
        om = np.sqrt((modes.modal_stiffness + kf * norm * paired) / mk)
        xi = cf * norm * paired / mk / (2 * om)
        rough = np.minimum(rough, stability_limits(xi, psi, phi) / om)
    keys = list(groups)
    group_rough = {g: float(np.min(rough[groups[g]])) for g in keys}
    order = sorted(keys, key=group_rough.get)
    if exact_below_s is not None:
        order = [g for g in order if group_rough[g] < exact_below_s] or order[:1]
    elif candidates is not None:
        order = order[:candidates]
    out = rough.copy()
    by_size: dict[int, list] = {}  # groups of one size are checked together
    for g in order:
        by_size.setdefault(len(groups[g]), []).append(g)
    for same in by_size.values():
        mats = [_group_matrices(groups[g], sign, norm, vertical, lateral, torsion, fastener, foot_height_m)
                for g in same]
        steps = group_stable_steps(*(np.stack(x) for x in zip(*mats)), psi, phi)
        for g, dt in zip(same, steps):
            out[groups[g]] = dt
    # groups not checked exactly keep their estimate, but never above the least exact one
    if exact_below_s is None and candidates is not None and len(order) < len(keys):
        checked = {k for g in order for k in groups[g]}
        floor = min(out[k] for k in checked)
        for k in range(nm):
            if k not in checked:
                out[k] = max(out[k], floor)
    return out


def _directions(vertical, lateral, torsion, f, h):
    out = [(vertical, f.stiffness_n_m, f.damping_n_s_m)]
    if lateral is not None:
        out.append((lateral, f.lateral_stiffness_n_m, f.lateral_damping_n_s_m))
        out.append((torsion, f.rotational_stiffness_n_m_rad + h * h * f.lateral_stiffness_n_m,
                    f.rotational_damping_n_m_s_rad + h * h * f.lateral_damping_n_s_m))
    return out


def _group_matrices(ks, sign, norm, vertical, lateral, torsion, f, h):
    """M, C, K of one alias group: vertical block, and the coupled lateral–torsion block."""
    g = len(ks)
    ptp = np.array([[sign[a] * sign[b] * norm[a] for b in ks] for a in ks])
    blocks = [("v", vertical)] + ([("l", lateral), ("t", torsion)] if lateral is not None else [])
    n = g * len(blocks)
    m = np.zeros((n, n))
    c = np.zeros((n, n))
    k = np.zeros((n, n))
    for i, (_, modes) in enumerate(blocks):
        s = slice(i * g, (i + 1) * g)
        m[s, s] = np.diag(modes.modal_mass[ks])
        k[s, s] = np.diag(modes.modal_stiffness[ks])
    k[:g, :g] += f.stiffness_n_m * ptp
    c[:g, :g] += f.damping_n_s_m * ptp
    if lateral is not None:
        sl, st = slice(g, 2 * g), slice(2 * g, 3 * g)
        for mat, kl, kr in ((k, f.lateral_stiffness_n_m, f.rotational_stiffness_n_m_rad),
                            (c, f.lateral_damping_n_s_m, f.rotational_damping_n_m_s_rad)):
            mat[sl, sl] += kl * ptp
            mat[sl, st] += -h * kl * ptp
            mat[st, sl] += -h * kl * ptp
            mat[st, st] += (h * h * kl + kr) * ptp
    return m, c, k


def modal_candidates(system: CoupledSystem, contact_load_factor: float = 2.0, n_stiff: int = 8, n_damped: int = 4):
    """(ω [rad/s], ξ, label) of the stiffest and the most damped modes of the linearised system."""
    m, c, k = linearised_matrices(system, contact_load_factor)
    s = _scaling(m)
    a_k = (s @ k @ s).tocsr()
    a_c = (s @ c @ s).tocsr()
    names = system.dof_names()
    out = []
    n = a_k.shape[0]
    if n <= DENSE_LIMIT:
        w2, vec_k = scipy.linalg.eigh(a_k.toarray())
        w2, vec_k = w2[-n_stiff:], vec_k[:, -n_stiff:]
        cw, vec_c = scipy.linalg.eigh(a_c.toarray())
        cw, vec_c = cw[-n_damped:], vec_c[:, -n_damped:]
    else:
        w2, vec_k = spl.eigsh(a_k, k=min(n_stiff, n - 2), which="LA", tol=1e-6)
        cw, vec_c = (spl.eigsh(a_c, k=min(n_damped, n - 2), which="LA", tol=1e-6) if a_c.nnz
                     else (np.zeros(0), np.zeros((n, 0))))
    for i in range(w2.size):
        if w2[i] <= 0:
            continue
        v = vec_k[:, i]
        om = math.sqrt(w2[i])
        xi = float(v @ (a_c @ v)) / (2.0 * om * float(v @ v))
        out.append((om, max(xi, 0.0), names[int(np.argmax(np.abs(s @ v)))]))
    for i in range(cw.size):
        v = vec_c[:, i]
        om2 = float(v @ (a_k @ v)) / float(v @ v)
        if om2 <= 0:
            continue
        om = math.sqrt(om2)
        out.append((om, max(cw[i], 0.0) / (2.0 * om), names[int(np.argmax(np.abs(s @ v)))]))
    return out


def _describe(xi, label, psi, phi) -> str:
    if math.isnan(xi):
        return label
    return f"damping ratio {xi:.3f}, mostly {label}; Ω = ωΔt must stay below {stability_limit(xi, psi, phi):.3f}"


def subsystem_candidates(system: CoupledSystem, contact_load_factor: float = 2.0, psi: float = 0.5,
                         phi: float = 0.5) -> list[tuple[float, float, float, str]]:
    """(Δt limit, ω, ξ, label) of each non-rail subsystem on fixed neighbours.

    One slab on its springs with its fasteners held by fixed rails (exact), its
    rigid lateral motion (exact), one block (exact), the vehicle with its
    wheels on Hertz springs against fixed rails (per mode, Rayleigh ξ).
    """
    from ..contact.hertz import hertz_coefficient, hertz_stiffness

    tr, veh = system.track, system.vehicle
    f = tr.fastener
    out = []
    if tr.slab is not None:
        on = tr.slab_of_fastener == 0
        psi_f = tr.fastener_slab_shapes[:, on, :].reshape(-1, tr.n_slab_modes)
        k = tr.slab.stiffness + f.stiffness_n_m * psi_f.T @ psi_f
        c = tr.slab.damping + f.damping_n_s_m * psi_f.T @ psi_f
        if tr.spatial:
            dpsi = tr.fastener_slab_slopes[:, on, :].reshape(-1, tr.n_slab_modes)
            k = k + f.rotational_stiffness_n_m_rad * dpsi.T @ dpsi
            c = c + f.rotational_damping_n_m_s_rad * dpsi.T @ dpsi
        m = np.eye(tr.n_slab_modes)
        dt = group_stable_step(m, c, k, psi, phi)
        out.append((dt, math.sqrt(np.linalg.eigvalsh(k).max()), float("nan"), "a floating slab on its springs"))
        if tr.spatial:
            n_f = int(on.sum()) * tr.n_rails
            k2 = tr.slab.lateral_stiffness + f.lateral_stiffness_n_m * np.diag([n_f, 0.0])
            c2 = tr.slab.lateral_damping + f.lateral_damping_n_s_m * np.diag([n_f, 0.0])
            out.append((group_stable_step(np.diag(tr.slab.lateral_mass), c2, k2, psi, phi), 0.0, float("nan"),
                        "a slab's lateral and yaw motion"))
    if tr.block is not None:
        b = tr.block
        for kk, cc, name in ((f.stiffness_n_m + b.stiffness_n_m, f.damping_n_s_m + b.damping_n_s_m, "vertical"),
                             (f.lateral_stiffness_n_m + b.lateral_stiffness_n_m,
                              f.lateral_damping_n_s_m + b.lateral_damping_n_s_m, "lateral")):
            dt = group_stable_step([[b.mass_kg]], [[cc]], [[kk]], psi, phi)
            out.append((dt, math.sqrt(kk / b.mass_kg), cc / (2 * math.sqrt(kk * b.mass_kg)), f"a block ({name})"))
    if veh.n_dof:
        k = veh.stiffness.copy()
        for w in range(veh.n_wheelsets):
            zi = veh.wheelset_dofs[w, 1]
            if zi >= 0:
                kh = hertz_stiffness(contact_load_factor * veh.static_wheel_load_N[w],
                                     hertz_coefficient(veh.wheel_radius_m[w]))
                k[zi, zi] += tr.n_rails * kh
        mh = np.linalg.cholesky(veh.mass)
        li = np.linalg.inv(mh)
        a_k = li @ k @ li.T
        a_c = li @ veh.damping @ li.T
        w2, vec = np.linalg.eigh(0.5 * (a_k + a_k.T))
        for i in range(w2.size):
            if w2[i] <= 0:
                continue
            om = math.sqrt(w2[i])
            xi = max(float(vec[:, i] @ a_c @ vec[:, i]) / (2 * om), 0.0)
            j = int(np.argmax(np.abs(li.T @ vec[:, i])))
            out.append((stability_limit(xi, psi, phi) / om, om, xi, f"vehicle DOF {veh.dof_names[j]}"))
    return out


def check_time_step(system: CoupledSystem, time_step_s: float, psi: float = 0.5, phi: float = 0.5,
                    policy: str = "refuse", output_step_s: float | None = None,
                    contact_load_factor: float = 2.0) -> StepCheck:
    """Check Δt before a run; refuse with the largest stable Δt, or adapt.

    The rails' alias groups and every subsystem (slab, block, vehicle on its
    contact springs) are checked; a model small enough (≤ ``DENSE_LIMIT``
    DOFs) is also checked as a whole from all its eigenvalues.

    Parameters
    ----------
    system : CoupledSystem
    time_step_s : float
        Requested Δt [s].
    psi, phi : float
        Zhai parameters.
    policy : str
        "refuse" (raise :class:`~fstopt.config.errors.InputError`) or "adapt".
    output_step_s : float, optional
        An adapted Δt is chosen as output_step / n (an integer number of steps per output).
    contact_load_factor : float
        The Hertz springs are linearised at this multiple of the static load
        (stiffer than at rest: dynamic loads exceed the static ones).

    Returns
    -------
    StepCheck
    """
    tr = system.track
    groups = rail_group_steps(tr.vertical, tr.n_fasteners, tr.fastener, tr.foot_height_m, tr.lateral, tr.torsion,
                              psi, phi)
    k = int(np.argmin(groups))
    members = np.nonzero(np.isclose(groups, groups[k], rtol=1e-12, atol=0.0))[0]
    top = int(members.max())
    best = (float(groups[k]), float(tr.vertical.omega_rad_s[top]), float("nan"),
            f"rail mode {top + 1} coupled to its aliases through the fastener damping")
    omega_max = float(tr.vertical.omega_rad_s.max())
    for dt, om, xi, label in subsystem_candidates(system, contact_load_factor, psi, phi):
        if dt < best[0]:
            best = (dt, om, xi, label)
    if system.n_total <= DENSE_LIMIT:
        for om, xi, label in modal_candidates(system, contact_load_factor):
            omega_max = max(omega_max, om)
            dt = stability_limit(xi, psi, phi) / om
            if dt < best[0]:
                best = (dt, om, xi, label)
    dt_stable, om, xi, label = best
    # the subsystems are checked one by one; their weak mutual couplings move the true limit by
    # a few tenths of a per cent (measured against the full amplification matrix), hence the 1 %
    dt_stable *= 1.0 - SAFETY
    adapted = False
    dt = float(time_step_s)
    if dt > dt_stable:
        if policy != "adapt":
            raise InputError(
                f"field 'solver.time_step': {dt:.4g} s is above the stability limit of the explicit Zhai method "
                f"for this model; the largest stable time step is {dt_stable:.4g} s (set by the mode at "
                f"{om / (2 * math.pi):.1f} Hz, {_describe(xi, label, psi, phi)}). Use solver.time_step ≤ "
                f"{dt_stable:.3g} s, fewer rail modes "
                "(solver.rail_modes), or solver.on_unstable_step: adapt."
            )
        target = 0.95 * dt_stable
        if output_step_s:
            n = math.ceil(output_step_s / target - 1e-12)
            dt = output_step_s / n
        else:
            dt = target
        adapted = True
    return StepCheck(dt, float(time_step_s), dt_stable, om, xi, label, omega_max / (2 * math.pi), adapted)
