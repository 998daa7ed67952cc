"""Vertical wheel/rail contact with the signature of the spatial contact.

``vertical_contact(ws_q, ws_v, rail_q, rail_v, irr, irr_rate, params, wheel_force, rail_force, record)``
(shapes in :mod:`fstopt.dynamics.loop`) fills the generalised forces on the
wheelset DOFs [y, z, roll, yaw, pitch], the forces on each rail [lateral,
vertical, torque] and the record [normal force, vertical force P, lateral
force Q, longitudinal creep, lateral creep, spin moment] and, when the record
has a seventh column, the compression δ [m] (negative: the wheel has lifted).

``params[w] = [G, semi-span, F, constant]``:

- constant = 0: Hertz, P = (δ/G)^{3/2} on each wheel with δ = z_wheel − (w_rail + r_v),
  z_wheel = z + y_r φ when the wheelset rolls (y_r = ∓ semi-span, z down), and
  exactly 0 when δ ≤ 0 (the wheel has lifted; the loop records the gap);
- constant = 1: a constant load F on each rail (moving forces; G unused).

One function for every vertical vehicle keeps one compiled loop for all of them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..contact.hertz import hertz_coefficient


@njit(cache=True)
def vertical_contact(ws_q, ws_v, rail_q, rail_v, irr, irr_rate, params, wheel_force, rail_force, record):
    n_w = rail_q.shape[0]
    n_r = rail_q.shape[1]
    for w in range(n_w):
        flex = params[w, 0]
        span = params[w, 1]
        load = params[w, 2]
        constant = params[w, 3] > 0.5
        for c in range(5):
            wheel_force[w, c] = 0.0
        for r in range(n_r):
            delta = 1.0  # a constant load never lifts
            if constant:
                p = load
            else:
                y_r = 0.0
                if n_r == 2:
                    y_r = -span if r == 0 else span
                z = ws_q[w, 1] + y_r * ws_q[w, 2]
                delta = z - rail_q[w, r, 1] - irr[w, r, 1]
                p = 0.0
                if delta > 0.0:
                    p = (delta / flex) ** 1.5
                wheel_force[w, 1] -= p
                wheel_force[w, 2] -= y_r * p
            rail_force[w, r, 0] = 0.0
            rail_force[w, r, 1] = p
            rail_force[w, r, 2] = 0.0
            record[w, r, 0] = p
            record[w, r, 1] = p
            for c in range(2, 6):
                record[w, r, c] = 0.0
            if record.shape[2] > 6:
                record[w, r, 6] = delta


def hertz_parameters(vehicle, tread: str = "conical") -> np.ndarray:
    """``params`` of :func:`vertical_contact` for Hertz wheels: [G(R), semi-span, 0, 0]."""
    g = np.array([hertz_coefficient(r, tread) for r in vehicle.wheel_radius_m])
    z = np.zeros_like(g)
    return np.ascontiguousarray(np.stack([g, vehicle.contact_semi_span_m, z, z], axis=1))


def moving_force_parameters(vehicle) -> np.ndarray:
    """``params`` of :func:`vertical_contact` for constant loads: [1, semi-span, F, 1]."""
    f = np.asarray(vehicle.wheel_force_N, dtype=float)
    one = np.ones_like(f)
    return np.ascontiguousarray(np.stack([one, vehicle.contact_semi_span_m, f, one], axis=1))


@njit(cache=True)
def constant_rail_loads(ws_q, ws_v, rail_q, rail_v, irr, irr_rate, params, wheel_force, rail_force, record):
    """Moving constant loads in three directions, for verifying the rails' lateral and torsional response.

    ``params[w] = [Q, P, M]``: on each rail a lateral force Q outward (toward the field side), a
    vertical force P and a torque M outward; the wheelset feels nothing (it is carried, not coupled).
    """
    for w in range(rail_q.shape[0]):
        for c in range(5):
            wheel_force[w, c] = 0.0
        for r in range(rail_q.shape[1]):
            sign = -1.0 if (rail_q.shape[1] == 2 and r == 0) else 1.0  # outward on both rails
            rail_force[w, r, 0] = sign * params[w, 0]
            rail_force[w, r, 1] = params[w, 1]
            rail_force[w, r, 2] = sign * params[w, 2]
            record[w, r, 0] = params[w, 1]
            record[w, r, 1] = params[w, 1]
            record[w, r, 2] = sign * params[w, 0]
            for c in range(3, 6):
                record[w, r, c] = 0.0
            if record.shape[2] > 6:
                record[w, r, 6] = 1.0  # never lifts
