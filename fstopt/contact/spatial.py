"""Spatial wheel/rail coupling: normal, creep and flange forces between wheelsets and moving rails.

Per wheel, the relative position of wheel and rail is wheelset motion minus
rail motion minus irregularity (Chen & Zhai 2004): in the mirrored frame of
that wheel (e outward, z down; the left wheel is the mirror image of a right
one, σ = −1 left, +1 right)

    u   = σ (y − r0 φ − v − H θ − y_irr)          lateral position over the rail
    α   = σ (φ − θ)                               tilt relative to the rail
    z_r = z + σ b0 φ − w − z_irr − σ θ (ζ_ref + u) depth of the wheel's reference point

(y, z, φ wheelset; v, w, θ rail lateral, vertical, roll about its axis; H the
running surface above that axis; b0 the tape-circle semi-span; ζ_ref the rail
reference point from the rail axis). The geometry gives the touching depth
h(u, α), the contact angle δ and the contact point; the penetration is
δz = z_r − h, the normal approach δn = δz cos δ, and the normal force
N = (δn/G)^(3/2) (Zhai's G) or C δn^(3/2) (Hertz constant of the local
curvatures) for δn > 0, exactly 0 otherwise. Its generalised forces on the
wheelset and rail DOFs are −N cos δ ∂δz/∂q by the chain rule through u, α and
z_r, with ∂h/∂u and ∂h/∂α of the interpolated table: the normal contact is
exactly conservative for the geometry it uses (∂h/∂u = −tan δ and
∂h/∂α = −e_w at the table nodes, so the forces act along the contact normal at
the contact point).

Creepages are the slip velocity of wheel against rail material at the contact
point over the speed V: longitudinal V(1 − r/r0) + r β̇ − ψ̇ℓ, lateral (in the
contact plane) (ẏ − Vψ − r φ̇ − rail) cos δ − (ż + ℓ φ̇ − rail) sin δ, spin
(ω·n)/V with the wheel's spin −V/r0 + β̇ and yaw rate ψ̇ (+Vκ on a curve).
Kalker's linear forces F_x = −f11 ξx, F_y = −f22 ξy − f23 ξsp,
M_z = f23 ξy − f33 ξsp on the Hertz ellipse of the current N, then scaled to
the friction limit by Shen–Hedrick–Elkins.

``params`` rows (one per wheelset) hold the constants; for real profiles the
geometry table (α × u × 11, see :mod:`fstopt.contact.layout`) is packed into
the same row after a header, so the force routine keeps the plain
``(ws_q, ws_v, rail_q, rail_v, irr, irr_rate, params, wheel_force, rail_force, record)``
signature.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..config.vehicle import WheelRail
from .creep import KALKER_TABLE_NU_025
from .geometry import hertz_constants, table_for
from .hertz import hertz_coefficient
from .layout import (  # noqa: F401  (the params row layout is re-exported here)
    C_DH_DALPHA,
    C_DH_DU,
    HEADER,
    N_COLUMNS,
    P_A0,
    P_B0,
    P_CON_A1,
    P_CON_B1,
    P_CON_C,
    P_CONICITY,
    P_DA,
    P_DU,
    P_FLANGE_GAP,
    P_FLANGE_K,
    P_G,
    P_KAPPA,
    P_LAW,
    P_MODE,
    P_MU,
    P_NA,
    P_NU,
    P_R0,
    P_R_TAPE,
    P_RAIL_H,
    P_SHEAR,
    P_SPEED,
    P_U0,
    P_ZETA_REF,
    PARAM_NAMES,
    table_header,
    table_lookup,
)

RECORD_NAMES = ("normal_N", "vertical_N", "lateral_N", "longitudinal_creep_N", "lateral_creep_N", "spin_moment_Nm")

_KALKER_LOG_G = np.log(KALKER_TABLE_NU_025[:, 0]).copy()
_KALKER_C = KALKER_TABLE_NU_025[:, 1:].copy()

# Rail-head curvature radius used by the conical option's Hertz constants (CHN60 crown) [m].
_CONE_RAIL_CROWN_RADIUS_M = 0.3


def _rows_for(vehicle, contact):
    n_w = len(np.atleast_1d(vehicle.wheel_radius_m))
    if contact is None:
        contact = getattr(vehicle, "wheel_rail", None)
    if contact is None and getattr(vehicle, "cars", None) is not None:
        contact = [car.wheel_rail for car in vehicle.cars]
    if contact is None and getattr(getattr(vehicle, "train", None), "cars", None) is not None:
        contact = [car.wheel_rail for car in vehicle.train.cars]
    if contact is None:
        contact = WheelRail()
    if isinstance(contact, WheelRail):
        return [contact] * n_w
    contact = list(contact)
    if len(contact) == n_w:
        return contact
    car_of = getattr(vehicle, "car_of_wheelset", None)
    if car_of is not None and len(car_of) == n_w and len(car_of) and max(car_of) < len(contact):
        return [contact[int(c)] for c in car_of]
    if n_w % len(contact) == 0:  # one per car: repeat over its wheelsets
        per = n_w // len(contact)
        return [c for c in contact for _ in range(per)]
    raise ValueError(f"contact: got {len(contact)} wheel/rail pairings for {n_w} wheelsets")


def contact_parameters(vehicle, track=None, contact=None, *, curvature_1_per_m: float | None = None) -> np.ndarray:
    """Per-wheelset contact constants, shape (n_w, P), float64.

    Parameters
    ----------
    vehicle
        Anything with ``wheel_radius_m``, ``contact_semi_span_m`` (n_w,) and
        ``speed_m_s``; the wheel/rail pairing comes from ``contact`` or, if that
        is None, from ``vehicle.wheel_rail`` / ``vehicle.cars[i].wheel_rail`` /
        ``vehicle.train.cars[i].wheel_rail`` (one per wheelset or per car), else
        the default :class:`~fstopt.config.vehicle.WheelRail`. A per-car list is
        spread over the wheelsets by ``vehicle.car_of_wheelset`` if present,
        else four consecutive wheelsets per car.
    track
        :class:`fstopt.config.track.Track` (checked for a consistent rail
        spacing; the rail profile itself is the pairing's ``rail_profile``).
    contact
        A :class:`~fstopt.config.vehicle.WheelRail`, or a list of them (per
        wheelset or per car).
    curvature_1_per_m
        Track curvature (positive to the right); default
        ``vehicle.curvature_1_per_m`` if present, else 0.

    Returns
    -------
    ndarray
        Row k: header (see ``PARAM_NAMES``) and, for the profile pairs, the
        geometry table of wheelset k flattened after it. Rows are padded to the
        longest one.
    """
    radii = np.atleast_1d(np.asarray(vehicle.wheel_radius_m, dtype=float))
    spans = np.atleast_1d(np.asarray(vehicle.contact_semi_span_m, dtype=float))
    speed = float(vehicle.speed_m_s)
    if speed <= 0:
        raise ValueError(f"contact_parameters: the speed must be positive (got {speed} m/s)")
    if curvature_1_per_m is None:
        curvature_1_per_m = float(getattr(vehicle, "curvature_1_per_m", 0.0) or 0.0)
    pairs = _rows_for(vehicle, contact)
    rows = []
    for k, (r0, b0, pair) in enumerate(zip(radii, spans, pairs)):
        if track is not None and abs(getattr(track, "gauge_half", b0) - b0) > 0.01:
            raise ValueError(
                f"track.gauge_half ({track.gauge_half} m) and the contact semi-span of wheelset {k} "
                f"({b0} m) differ by more than 10 mm"
            )
        shear = pair.youngs_modulus / (2.0 * (1.0 + pair.poisson_ratio))
        head = np.zeros(HEADER)
        head[P_B0] = b0
        head[P_SPEED] = speed
        head[P_MU] = pair.friction
        head[P_SHEAR] = shear
        head[P_LAW] = 0.0 if pair.normal_law == "zhai" else 1.0
        head[P_RAIL_H] = pair.rail_head_height
        head[P_KAPPA] = curvature_1_per_m
        head[P_R_TAPE] = r0
        if pair.wheel_profile == "conical":
            head[P_MODE] = 0.0
            head[P_R0] = r0
            head[P_G] = hertz_coefficient(r0, "conical")
            head[P_CONICITY] = pair.conicity
            head[P_FLANGE_GAP] = pair.flangeway_clearance
            head[P_FLANGE_K] = pair.flange_stiffness
            delta = math.atan(pair.conicity)
            a1, b1, c = hertz_constants(0.5 * math.cos(delta) / r0, 0.5 / _CONE_RAIL_CROWN_RADIUS_M,
                                        pair.youngs_modulus, pair.poisson_ratio)
            head[P_CON_A1], head[P_CON_B1], head[P_CON_C] = float(a1), float(b1), float(c)
            rows.append(head)
            continue
        table = table_for(pair, r0)
        if abs(table.wheel_reference_semi_span_m - b0) > 2e-3:
            raise ValueError(
                f"wheelset {k}: the contact semi-span {b0:g} m disagrees with the tape-circle position "
                f"{table.wheel_reference_semi_span_m:g} m of the {pair.wheel_profile} wheels "
                f"(wheel_back_to_back/2 + 70 mm); make them agree"
            )
        head[P_MODE] = 1.0
        head[P_R0] = table.rolling_radius_ref_m
        head[P_B0] = table.wheel_reference_semi_span_m
        head[P_G] = hertz_coefficient(r0, "worn")
        head[P_U0:P_NA + 1] = table_header(table)[P_U0:P_NA + 1]
        head[P_ZETA_REF] = table.rail_reference_from_axis_m
        rows.append(np.concatenate([head, table.values.ravel()]))
    width = max(r.size for r in rows)
    out = np.zeros((len(rows), width))
    for k, r in enumerate(rows):
        out[k, : r.size] = r
    return out


@njit(cache=True, inline="always")
def _kalker(a_over_b):
    g = math.log(min(max(a_over_b, 0.1), 10.0))
    n = _KALKER_LOG_G.size
    j = 0
    while j < n - 2 and g > _KALKER_LOG_G[j + 1]:
        j += 1
    t = (g - _KALKER_LOG_G[j]) / (_KALKER_LOG_G[j + 1] - _KALKER_LOG_G[j])
    c11 = _KALKER_C[j, 0] + t * (_KALKER_C[j + 1, 0] - _KALKER_C[j, 0])
    c22 = _KALKER_C[j, 1] + t * (_KALKER_C[j + 1, 1] - _KALKER_C[j, 1])
    c23 = _KALKER_C[j, 2] + t * (_KALKER_C[j + 1, 2] - _KALKER_C[j, 2])
    c33 = _KALKER_C[j, 3] + t * (_KALKER_C[j + 1, 3] - _KALKER_C[j, 3])
    return c11, c22, c23, c33


@njit(cache=True, inline="always")
def _wheel_geometry(p, mode, u, alpha, geo):
    """Contact geometry of one wheel at (u, α) into ``geo`` (N_COLUMNS + 2 values, see
    :func:`_table_lookup`); returns the conical option's flange force."""
    if mode == 0:
        lam = p[P_CONICITY]
        geo[0] = -(lam - alpha) * u
        geo[1] = math.atan(lam - alpha)
        geo[2] = 0.0
        geo[3] = -u
        geo[4] = p[P_R_TAPE] + lam * u
        geo[5] = p[P_CON_A1]
        geo[6] = p[P_CON_B1]
        geo[7] = p[P_CON_C]
        geo[C_DH_DU] = -(lam - alpha)
        geo[C_DH_DALPHA] = u
        if u > p[P_FLANGE_GAP]:
            return p[P_FLANGE_K] * (u - p[P_FLANGE_GAP])
        return 0.0
    table_lookup(p, u, alpha, geo)
    return 0.0


@njit(cache=True)
def contact_state(ws_q, rail_q, irr, params, out):
    """Per-wheel relative position and contact geometry, for inspection and tests.

    ``out`` (n_w, 2, 8): [u, α, depth of the reference point below touch
    (penetration δz, negative = gap), contact angle δ, rolling radius,
    contact position on the wheel from its tape circle, on the rail from its
    reference point, flange force of the conical option].
    """
    geo = np.empty(N_COLUMNS)
    for k in range(ws_q.shape[0]):
        p = params[k]
        y = ws_q[k, 0]
        z = ws_q[k, 1]
        phi = ws_q[k, 2]
        r0 = p[P_R0]
        for s in range(2):
            sg = -1.0 if s == 0 else 1.0
            th_r = rail_q[k, s, 2]
            u = sg * (y - r0 * phi - rail_q[k, s, 0] - p[P_RAIL_H] * th_r - irr[k, s, 0])
            alpha = sg * (phi - th_r)
            z_rel = z + sg * p[P_B0] * phi - rail_q[k, s, 1] - irr[k, s, 1] - sg * th_r * (p[P_ZETA_REF] + u)
            flange = _wheel_geometry(p, int(p[P_MODE]), u, alpha, geo)
            out[k, s, 0] = u
            out[k, s, 1] = alpha
            out[k, s, 2] = z_rel - geo[0]
            out[k, s, 3] = geo[1]
            out[k, s, 4] = geo[4]
            out[k, s, 5] = geo[3]
            out[k, s, 6] = geo[2]
            out[k, s, 7] = flange


@njit(cache=True)
def wheel_rail_forces(ws_q, ws_v, rail_q, rail_v, irr, irr_rate, params, wheel_force, rail_force, record):
    """Wheel/rail forces of all wheelsets, filled in place.

    Parameters
    ----------
    ws_q, ws_v : (n_w, 5)
        Wheelset [y, z, roll, yaw, pitch] and their rates (m, rad; m/s, rad/s).
    rail_q, rail_v : (n_w, 2, 3)
        Rail [lateral v, vertical w, roll θ about its axis] under each wheel,
        rail 0 left, 1 right, and their rates.
    irr, irr_rate : (n_w, 2, 2)
        [lateral, vertical] irregularity of each rail at the wheel and its time rate.
    params : (n_w, P)
        From :func:`contact_parameters`.
    wheel_force : (n_w, 5), out
        Generalised forces on [y, z, roll, yaw, pitch] (N, N·m).
    rail_force : (n_w, 2, 3), out
        [lateral, vertical, torque about the rail axis] on each rail at the wheel.
    record : (n_w, 2, 6), (n_w, 2, 7) or (n_w, 2, 10), out
        [normal N, vertical P (wheel load, positive pressing the rail down),
        lateral Q (wheel on rail, positive toward the field side), longitudinal
        creep force (positive forward), lateral creep force (in the contact
        plane, positive outward), spin moment (about the contact normal of
        each wheel's own mirrored frame)] — lateral quantities are in each
        wheel's own frame, so Q > 0 on both rails means gauge spreading. A 7th
        column, if present, gets the normal approach δn [m] (negative: the
        separation of a lifted wheel); columns 8–10, if present, ∂ξ_y/∂ of the
        rail's [lateral, vertical, roll] rate [s/m, s/m, s]: the rail's velocity
        enters the forces only through the lateral creepage ξ_y.
    """
    n_w = ws_q.shape[0]
    geo = np.empty(N_COLUMNS)
    has_gap = record.shape[2] > 6
    has_creep_direction = record.shape[2] > 9
    for k in range(n_w):
        p = params[k]
        y = ws_q[k, 0]
        z = ws_q[k, 1]
        phi = ws_q[k, 2]
        psi = ws_q[k, 3]
        dy = ws_v[k, 0]
        dz = ws_v[k, 1]
        dphi = ws_v[k, 2]
        dpsi = ws_v[k, 3]
        dbeta = ws_v[k, 4]
        r0 = p[P_R0]
        b0 = p[P_B0]
        speed = p[P_SPEED]
        head_h = p[P_RAIL_H]
        zeta_ref = p[P_ZETA_REF]
        mode = int(p[P_MODE])
        for j in range(5):
            wheel_force[k, j] = 0.0
        for s in range(2):
            sg = -1.0 if s == 0 else 1.0
            v_r = rail_q[k, s, 0]
            w_r = rail_q[k, s, 1]
            th_r = rail_q[k, s, 2]
            dv_r = rail_v[k, s, 0]
            dw_r = rail_v[k, s, 1]
            dth_r = rail_v[k, s, 2]
            u = sg * (y - r0 * phi - v_r - head_h * th_r - irr[k, s, 0])
            alpha = sg * (phi - th_r)
            z_rel = z + sg * b0 * phi - w_r - irr[k, s, 1] - sg * th_r * (zeta_ref + u)
            flange = _wheel_geometry(p, mode, u, alpha, geo)
            depth = geo[0]
            delta = geo[1]
            e_rail = geo[2]
            e_wheel = geo[3]
            r_w = geo[4]
            a1 = geo[5]
            b1 = geo[6]
            hertz_c = geo[7]
            cos_d = math.cos(delta)
            sin_d = math.sin(delta)
            approach = (z_rel - depth) * cos_d
            normal = 0.0
            fx = 0.0
            fy = 0.0
            mz = 0.0
            if approach > 0.0:
                if p[P_LAW] == 0.0:
                    ag = approach / p[P_G]
                    normal = ag * math.sqrt(ag)
                else:
                    normal = hertz_c * approach * math.sqrt(approach)  # cheaper than ** 1.5
                arm = b0 + e_wheel
                yaw_rate = sg * (dpsi + speed * p[P_KAPPA])
                slip_x = speed * (1.0 - r_w / r0) + r_w * dbeta - yaw_rate * arm
                rail_lat = sg * (dv_r + head_h * dth_r + irr_rate[k, s, 0])
                slip_y = sg * dy - speed * sg * psi - sg * dphi * r_w - rail_lat
                slip_z = dz + sg * dphi * arm - (dw_r + irr_rate[k, s, 1] + sg * dth_r * (zeta_ref + e_rail))
                xi_x = slip_x / speed
                xi_y = (slip_y * cos_d - slip_z * sin_d) / speed
                xi_sp = ((-speed / r0 + dbeta) * sin_d + yaw_rate * cos_d) / speed
                n13 = np.cbrt(normal)
                a = a1 * n13
                b = b1 * n13
                c11, c22, c23, c33 = _kalker(a / b)
                g = p[P_SHEAR]
                ab = a * b
                f11 = g * ab * c11
                f22 = g * ab * c22
                f23 = g * ab * math.sqrt(ab) * c23
                f33 = g * ab * ab * c33
                fx = -f11 * xi_x
                fy = -f22 * xi_y - f23 * xi_sp
                mz = f23 * xi_y - f33 * xi_sp
                # Shen-Hedrick-Elkins saturation at the friction limit.
                resultant = math.sqrt(fx * fx + fy * fy)
                limit = p[P_MU] * normal
                if limit <= 0.0:  # frictionless contact
                    fx = 0.0
                    fy = 0.0
                    mz = 0.0
                elif resultant > 0.0:
                    beta_s = resultant / limit
                    if beta_s <= 3.0:
                        eps = (beta_s - beta_s * beta_s / 3.0 + beta_s**3 / 27.0) / beta_s
                    else:
                        eps = 1.0 / beta_s
                    fx *= eps
                    fy *= eps
                    mz *= eps
            # Normal contact: exactly -dU/dq of the contact energy of the interpolated geometry
            # (U = ∫ N dδn, δn = δz cos δ at the current δ), by the chain rule through u, α, z_r.
            g_u = -geo[C_DH_DU] - sg * th_r  # ∂δz/∂u (touching depth and the rail-roll term of z_r)
            h_a = geo[C_DH_DALPHA]
            nz = normal * cos_d
            n_y = -sg * nz * g_u
            n_roll = -sg * nz * (b0 - r0 * g_u - h_a)
            n_rail_lat = sg * nz * g_u
            n_rail_tor = sg * nz * (zeta_ref + u + head_h * g_u - h_a)
            # Creep and flange forces at the contact point, mirrored frame (e outward, z down).
            c_e = fy * cos_d - flange
            c_z = -fy * sin_d
            arm = b0 + e_wheel
            m_x = arm * c_z - r_w * c_e
            m_y = r_w * fx + mz * sin_d
            m_z = -arm * fx + mz * cos_d
            wheel_force[k, 0] += n_y + sg * c_e
            wheel_force[k, 1] += -nz + c_z
            wheel_force[k, 2] += n_roll + sg * m_x
            wheel_force[k, 3] += sg * m_z
            wheel_force[k, 4] += m_y
            # Reactions on the rail: the contact point is head_h above its axis, zeta_ref + e_rail outward of it.
            lever = zeta_ref + e_rail
            rail_force[k, s, 0] = n_rail_lat - sg * c_e
            rail_force[k, s, 1] = nz - c_z
            rail_force[k, s, 2] = n_rail_tor - sg * lever * c_z - sg * head_h * c_e
            record[k, s, 0] = normal
            record[k, s, 1] = nz - c_z
            record[k, s, 2] = sg * rail_force[k, s, 0]
            record[k, s, 3] = fx
            record[k, s, 4] = fy
            record[k, s, 5] = mz
            if has_gap:
                record[k, s, 6] = approach
            if has_creep_direction:
                # ∂ξ_y/∂(rail lateral, vertical, roll rate): the only way the rail's velocity enters
                record[k, s, 7] = -sg * cos_d / speed
                record[k, s, 8] = sin_d / speed
                record[k, s, 9] = sg * (lever * sin_d - head_h * cos_d) / speed
