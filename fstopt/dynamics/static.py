"""Static equilibrium of the train standing on the track: the state every run starts from.

The track is linear, so its response at the contact points is a flexibility
matrix H (rail displacement at contact c per unit force at contact c'),
H = Zᵀ K_T⁻¹ Z with Z the mode shapes at the wheels. What remains is small
and nonlinear: the vehicle DOFs x_V and the rail displacements r at the
contacts, with

    K_V x_V − F_ext − S f_wheel(x_V, r) = 0,      r − H f_rail(x_V, r) = 0,

solved by Newton's method with a finite-difference Jacobian, evaluating the
same compiled contact law as the time loop. The full track state follows from
K_T u = Z f_rail. Starting the loop from here means no start-up transient:
only the moving load's departure from statics remains.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..contact.hertz import hertz_coefficient, hertz_compression
from ..errors import SimulationError
from ..track.flexibility import TrackFlexibility
from .assembly import CoupledSystem


class StaticSolveError(SimulationError):
    """The static equilibrium could not be found (e.g. the vehicle is not supported)."""


def _contact_columns(system: CoupledSystem, x_w: np.ndarray) -> tuple[sp.csc_matrix, list[tuple[int, int, int]]]:
    """Z (n_track × n_contacts) and the (wheelset, rail, component) of each column, wheels at ``x_w``."""
    tr, veh = system.track, system.vehicle
    blocks = tr.blocks()
    comps = [(1, "vertical")]
    if tr.spatial:
        comps = [(0, "lateral"), (1, "vertical"), (2, "torsion")]
    rows, cols, vals, labels = [], [], [], []
    col = 0
    for w in range(veh.n_wheelsets):
        z = tr.vertical.shape([x_w[w]])[0]
        for r in range(tr.n_rails):
            for comp, name in comps:
                off = blocks[f"rail.{name}"][0] + r * tr.n_modes
                rows.append(off + np.arange(tr.n_modes))
                cols.append(np.full(tr.n_modes, col))
                vals.append(z)
                labels.append((w, r, comp))
                col += 1
    if not labels:
        return sp.csc_matrix((system.n_track, 0)), labels
    z = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(system.n_track, col))
    return z, labels


def static_state(system: CoupledSystem, time_s: float = 0.0, tol: float = 1e-10, max_iter: int = 50) -> np.ndarray:
    """The static equilibrium state X (track DOFs then vehicle DOFs) with the wheels where they are at ``time_s``.

    Parameters
    ----------
    system : CoupledSystem
    time_s : float
        The wheels stand at x0 + v t.
    tol : float
        Convergence: residual norm relative to the static wheel load and to the
        rail deflection scale.
    max_iter : int
        Newton iterations.

    Returns
    -------
    ndarray (n_total,)
    """
    tr, veh = system.track, system.vehicle
    lu = system.cache.get("static_lu")
    if lu is None:  # the track's stiffness does not depend on where the wheels are: factorise once
        _, _, k_t = tr.matrices()
        n_rail = sum(size for name, (_, size) in tr.blocks().items() if name.startswith("rail."))
        lu = TrackFlexibility(k_t, n_rail)
        system.cache["static_lu"] = lu
    x_w = veh.wheelset_x0_m + veh.speed_m_s * time_s
    z, labels = _contact_columns(system, x_w)
    n_c = len(labels)
    n_v = veh.n_dof
    if n_c == 0:
        return np.zeros(system.n_total)
    u_cols = lu.solve(z.toarray())
    h = z.T @ u_cols  # (n_c, n_c) flexibility at the contacts
    work = system.work()
    contact = system.contact
    params = system.Veh.params
    nw, nr = veh.n_wheelsets, tr.n_rails
    irr = np.zeros((nw, nr, 2))
    irr_rate = np.zeros((nw, nr, 2))
    if system.Irr.active:
        from .loop import _hermite

        for w in range(nw):
            for r in range(nr):
                x = x_w[w]
                irr[w, r, 1] = _hermite(system.Irr.values, system.Irr.slopes, system.Irr.x0, system.Irr.dx, r, x)[0]
                irr[w, r, 0] = _hermite(system.Irr.values, system.Irr.slopes, system.Irr.x0, system.Irr.dx, 2 + r, x)[0]
        if system.Veh.profile_only == 1 and nr == 2:
            irr[:, :, 1] = irr[:, :, 1].mean(axis=1, keepdims=True)  # as the loop: the profile only
    ws_dofs = veh.wheelset_dofs
    zeros_ws = np.zeros((nw, 5))
    zeros_rail = np.zeros((nw, nr, 3))
    lab = np.array(labels, dtype=np.int64).reshape(-1, 3)
    has = ws_dofs >= 0
    ws_idx = np.where(has, ws_dofs, 0)

    def contact_forces(x_v, r_flat, ws_shift=None, rail_shift=None):
        ws_q = np.where(has, x_v[ws_idx], 0.0) if n_v else np.zeros((nw, 5))
        if ws_shift is not None:
            ws_q = ws_q + ws_shift
        rail_q = np.zeros((nw, nr, 3))
        rail_q[lab[:, 0], lab[:, 1], lab[:, 2]] = r_flat
        if rail_shift is not None:
            rail_q = rail_q + rail_shift
        contact(ws_q, zeros_ws, rail_q, zeros_rail, irr, irr_rate, params, work.wheel_force[:nw], work.rail_force[:nw],
                work.record[:nw])
        f_rail = work.rail_force[lab[:, 0], lab[:, 1], lab[:, 2]].copy()
        gen = np.zeros(n_v)
        np.add.at(gen, ws_dofs[has], work.wheel_force[:nw][has])
        return gen, f_rail

    load = max(float(np.mean(veh.static_wheel_load_N)), 1.0)
    if n_v == 0:
        _, f_rail = contact_forces(np.zeros(0), np.zeros(n_c))
        x = np.zeros(system.n_total)
        x[: system.n_track] = u_cols @ f_rail
        return x
    x_v0, r0 = _initial_guess(system, h, labels, irr, x_w)
    k_v, f_ext = veh.stiffness, veh.external_force
    r_scale = max(float(np.max(np.abs(r0))), 1e-6)

    # DOFs without static stiffness (wheelset spin) stay at zero; the others are unknowns
    held = np.zeros(n_v, dtype=bool)
    held[list(getattr(veh, "static_dofs_held", ()))] = True
    free = np.nonzero(~held)[0]
    x_v0 = x_v0.copy()
    x_v0[held] = 0.0

    def expand(y):
        x_v = np.zeros(n_v)
        x_v[free] = y[: free.size]
        return x_v, y[free.size:] * r_scale

    def residual(y):
        x_v, r_flat = expand(y)
        gen, f_rail = contact_forces(x_v, r_flat)
        res1 = ((k_v @ x_v - f_ext - gen) / load)[free]
        res2 = (r_flat - h @ f_rail) / r_scale
        return np.concatenate([res1, res2])

    # Each wheelset's contact depends on its own DOFs and its own rail points only, so one
    # perturbation per component, applied to every wheelset at once, gives the whole
    # contact Jacobian (5 + rails × components evaluations instead of one per unknown).
    comps = sorted({int(c) for c in lab[:, 2]})
    col_of = {(int(w), int(r), int(c)): i for i, (w, r, c) in enumerate(lab)}
    n_f = free.size
    pos_in_free = -np.ones(n_v, dtype=np.int64)
    pos_in_free[free] = np.arange(n_f)

    def jacobian(y):
        x_v, r_flat = expand(y)
        g0, f0 = contact_forces(x_v, r_flat)
        dg = np.zeros((n_v, n_v))  # ∂(wheelset generalised forces)/∂x_v
        df_x = np.zeros((n_c, n_v))
        dg_r = np.zeros((n_v, n_c))
        df_r = np.zeros((n_c, n_c))
        step_x = 1e-9
        for c in range(5):
            shift = np.zeros((nw, 5))
            shift[:, c] = step_x
            g1, f1 = contact_forces(x_v, r_flat, ws_shift=shift)
            for w in range(nw):
                i = ws_dofs[w, c]
                if i < 0:
                    continue
                rows = ws_dofs[w][ws_dofs[w] >= 0]
                dg[rows, i] = (g1[rows] - g0[rows]) / step_x
                cols = [col_of[(w, r, cc)] for r in range(nr) for cc in comps]
                df_x[cols, i] = (f1[cols] - f0[cols]) / step_x
        for r in range(nr):
            for cc in comps:
                shift = np.zeros((nw, nr, 3))
                shift[:, r, cc] = step_x
                g1, f1 = contact_forces(x_v, r_flat, rail_shift=shift)
                for w in range(nw):
                    j = col_of[(w, r, cc)]
                    rows = ws_dofs[w][ws_dofs[w] >= 0]
                    dg_r[rows, j] = (g1[rows] - g0[rows]) / step_x
                    cols = [col_of[(w, rr, c2)] for rr in range(nr) for c2 in comps]
                    df_r[cols, j] = (f1[cols] - f0[cols]) / step_x
        j11 = ((k_v - dg) / load)[np.ix_(free, free)]
        j12 = (-dg_r / load)[free, :] * r_scale
        j21 = (-(h @ df_x) / r_scale)[:, free]
        j22 = np.eye(n_c) - h @ df_r
        return np.block([[j11, j12], [j21, j22]])

    y = np.concatenate([x_v0[free], r0 / r_scale])
    res = residual(y)
    for _ in range(max_iter):
        if np.max(np.abs(res)) < tol:
            break
        jac = jacobian(y)
        try:
            dy = np.linalg.solve(jac, -res)
        except np.linalg.LinAlgError:
            raise StaticSolveError("the static problem is singular: is every vehicle body supported?") from None
        alpha = 1.0
        for _ in range(30):
            trial = residual(y + alpha * dy)
            if np.max(np.abs(trial)) < np.max(np.abs(res)) or alpha < 1e-6:
                break
            alpha *= 0.5
        y = y + alpha * dy
        res = trial
    if not np.max(np.abs(res)) < max(tol, 1e-7):
        raise StaticSolveError(f"static equilibrium did not converge (residual {np.max(np.abs(res)):.3g})")
    x_v, r_flat = expand(y)
    _, f_rail = contact_forces(x_v, r_flat)
    x = np.zeros(system.n_total)
    x[: system.n_track] = u_cols @ f_rail
    x[system.n_track:] = x_v
    return x


def _initial_guess(system: CoupledSystem, h, labels, irr, x_w):
    """Vehicle DOFs and contact displacements from the weight shares."""
    veh = system.vehicle
    n_v = veh.n_dof
    f0 = np.array([veh.static_wheel_load_N[w] if comp == 1 else 0.0 for (w, r, comp) in labels])
    r0 = h @ f0
    x_v = np.zeros(n_v)
    fixed = []
    for w in range(veh.n_wheelsets):
        rails = [r0[i] + irr[w, r, 1] for i, (ww, r, comp) in enumerate(labels) if ww == w and comp == 1]
        g = hertz_coefficient(veh.wheel_radius_m[w])
        for c in range(5):
            i = veh.wheelset_dofs[w, c]
            if i >= 0:
                fixed.append(i)
                if c == 1:
                    x_v[i] = float(np.mean(rails)) + hertz_compression(veh.static_wheel_load_N[w], g)
    fixed = np.array(sorted(set(fixed)), dtype=int)
    free = np.setdiff1d(np.arange(n_v), fixed)
    if free.size:
        k = veh.stiffness
        rhs = veh.external_force[free] - k[np.ix_(free, fixed)] @ x_v[fixed]
        try:
            x_v[free] = np.linalg.solve(k[np.ix_(free, free)], rhs)
        except np.linalg.LinAlgError:
            raise StaticSolveError("the vehicle's suspension does not hold its bodies (singular stiffness)") from None
    return x_v, r0


def quasi_static_start(system: CoupledSystem, step_s: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Static state at t = 0 and the velocities of the static state carried along at the train speed.

    A train at speed v does not start from rest: its static deflection bowl
    travels with it, so the rails already move (w_t = −v w_x). Starting with
    V = (X_static(+h) − X_static(−h)) / 2h removes that kinematic start-up
    jolt; only the genuinely dynamic part (inertia, damping) remains to settle.
    """
    x0 = static_state(system, 0.0)
    veh = system.vehicle
    if veh.speed_m_s == 0.0 or veh.n_wheelsets == 0:
        return x0, np.zeros_like(x0)
    length = system.track.rail_length_m

    def on_rail(t):
        x = veh.wheelset_x0_m + veh.speed_m_s * t
        return bool(np.all((x >= 0.0) & (x <= length)))

    # The velocities only remove a start-up jolt ahead of the recorded zone: if a
    # shifted static state does not converge, a one-sided difference or a start
    # from rest is an acceptable fallback, the equilibrium at t = 0 is not.
    if on_rail(-step_s) and on_rail(step_s):
        try:
            return x0, (static_state(system, step_s) - static_state(system, -step_s)) / (2.0 * step_s)
        except StaticSolveError:
            pass
    if on_rail(step_s):
        try:
            return x0, (static_state(system, step_s) - x0) / step_s
        except StaticSolveError:
            pass
    return x0, np.zeros_like(x0)
