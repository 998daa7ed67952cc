"""Lateral and torsional rail motion, and the spatial contact hook.

The constant-load law of the loop puts a constant lateral force, vertical force
and torque on each rail; the rails' quasi-static lateral deflection and roll are compared with an independent
finite-element model of a rail bending laterally and twisting on fasteners
that hold its foot. Then the real spatial car and contact run through the loop.
"""

from dataclasses import replace

import numpy as np
import pytest

from fstopt.config.scenario import Scenario
from fstopt.config.track import Track
from fstopt.dynamics import build_coupled, prepare, simulate_system, simulate_track, static_state
from fstopt.dynamics.loop import CONTACT_LAWS
from fstopt.dynamics.wheel_contact import constant_rail_loads
from fstopt.track.model import build_track
from fstopt.vehicle.simple import moving_force_system
from fstopt.vehicle.system import GRAVITY_M_S2

Q, P, M_T = 2.0e4, 6.0e4, 1.5e3  # N, N, N·m on the right rail (rail 1); mirrored on the left


def fe_lateral_torsion(length, fastener_x, track, load_x, h):
    """Independent reference: lateral Hermite beam (EI_z) + torsion bar (GK), fork supports at the
    ends, fasteners as a lateral spring at the foot (v − h_f θ) and a rotational spring on θ."""
    rail, f = track.rail, track.fastener
    ei, gk, hf = rail.youngs_modulus * rail.second_moment_lateral, rail.torsional_rigidity, rail.foot_height
    k_rot, _ = f.rotation(rail.foot_half_width)
    n = int(round(length / h)) + 1
    nd = 3 * n  # per node: v, v', θ
    K = np.zeros((nd, nd))
    kb = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    kt = gk / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
    for e in range(n - 1):
        b = [3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]
        K[np.ix_(b, b)] += kb
        t = [3 * e + 2, 3 * e + 5]
        K[np.ix_(t, t)] += kt
    for x in fastener_x:
        i = int(round(x / h))
        vi, ti = 3 * i, 3 * i + 2
        K[np.ix_([vi, ti], [vi, ti])] += f.lateral_stiffness * np.array([[1.0, -hf], [-hf, hf * hf]])
        K[ti, ti] += k_rot
    F = np.zeros(nd)
    i = int(round(load_x / h))
    F[3 * i] = Q
    F[3 * i + 2] = M_T
    fixed = {0, 2, 3 * (n - 1), 3 * (n - 1) + 2}
    free = [d for d in range(nd) if d not in fixed]
    u = np.zeros(nd)
    u[free] = np.linalg.solve(K[np.ix_(free, free)], F[free])
    return u[3 * i], u[3 * i + 2]


def lateral_run(n_modes):
    track = Track(preset="seed_fst", support="rigid")
    tm = build_track(track, 24 * 0.595 * 2, n_modes, spatial=True)
    point = tm.fastener_x_m[24] + 0.5 * tm.spacing_m
    x0 = point - 0.15
    veh = moving_force_system([P], [x0], 0.25, n_wheels=2)
    system = build_coupled(tm, veh, None, track, (x0, x0 + 0.3))
    params = np.array([[Q, P, M_T]])
    # constant loads in three directions (law 2): Q outward, P down, M_T outward on each rail
    system = replace(system, Veh=system.Veh._replace(params=params, rail_velocity=1,
                                                     law=CONTACT_LAWS.index(constant_rail_loads)))
    res = simulate_system(system, 1.2, 1e-4, output_step_s=1e-3, rail_points_m=[point], policy="adapt")
    return track, tm, res, point, x0


@pytest.fixture(scope="module")
def lateral_runs():
    return [lateral_run(f * 48) for f in (1, 2)]


def test_rail_lateral_deflection_and_roll_match_an_independent_model(lateral_runs):
    track, tm, res, point, x0 = lateral_runs[-1]
    ds = res.dataset
    t = ds["time"].values
    load_x = x0 + 0.25 * t
    k = np.argmin(np.abs(load_x - point))
    v = ds["rail_lateral_displacement"].sel(rail="right").isel(rail_point=0).values[k]
    th = ds["rail_roll"].sel(rail="right").isel(rail_point=0).values[k]
    v_ref, th_ref = fe_lateral_torsion(tm.rail_length_m, tm.fastener_x_m, track, point, tm.spacing_m / 10)
    # lateral bending converges fast; Saint-Venant torsion under a point torque converges as 1/N
    assert v == pytest.approx(v_ref, rel=0.01)
    assert th == pytest.approx(th_ref, rel=0.03)
    # the left rail is the mirror image
    v_left = ds["rail_lateral_displacement"].sel(rail="left").isel(rail_point=0).values[k]
    assert v_left == pytest.approx(-v, rel=1e-9)


def test_lateral_and_torsional_response_converges_with_modes(lateral_runs):
    errs = []
    for track, tm, res, point, x0 in lateral_runs:
        ds = res.dataset
        k = np.argmin(np.abs(x0 + 0.25 * ds["time"].values - point))
        th = ds["rail_roll"].sel(rail="right").isel(rail_point=0).values[k]
        _, th_ref = fe_lateral_torsion(tm.rail_length_m, tm.fastener_x_m, track, point, tm.spacing_m / 10)
        errs.append(abs(th - th_ref) / abs(th_ref))
    assert errs[1] < errs[0]


def test_lateral_fastener_forces_balance_the_lateral_load(lateral_runs):
    _, tm, res, point, x0 = lateral_runs[-1]
    ds = res.dataset
    total = ds["fastener_lateral_force"].sel(rail="right").sum("fastener").values
    # quasi-static: the fasteners carry the lateral wheel force (small part to the rail ends)
    assert np.median(total[len(total) // 3:]) == pytest.approx(Q, rel=0.01)


def test_spatial_car_static_loads_and_a_short_run():
    sc = Scenario(train={"cars": [{"preset": "a_type_motor"}], "speed": "80 km/h", "model": "spatial"},
                  track={"preset": "seed_fst", "support": "rigid"},
                  solver={"duration": 0.3, "record_length": 10.0, "lead": 5.0})
    system, _ = prepare(sc)
    x = static_state(system)
    _, work = system.forces(0.0, x, np.zeros_like(x))
    car = sc.train.cars[0]
    share = (car.car_body.mass + 2 * car.bogie.mass + 4 * car.wheelset.mass) * GRAVITY_M_S2 / 8
    assert np.allclose(work.record[:4, :, 1], share, rtol=1e-6)
    res = simulate_track(sc, progress=False)
    ds = res.dataset
    p = ds["vertical_force"].values
    assert np.all(np.abs(p - share) < 0.05 * share)
    # a symmetric car on a straight smooth track: the two wheels' lateral forces (positive toward
    # the field side) are mirror images
    q = ds["lateral_force"].values
    assert np.allclose(q[:, 0, :], q[:, 1, :], atol=1e-3 * share)
    assert res.summary()["Q_over_P_max"] < 0.2


def test_creep_jacobian_equals_central_differences_of_the_contact_law():
    """The implicit creep step's Jacobian is taken as rank one (the rail's velocity enters only
    through the lateral creepage); against three central differences of the contact law itself."""
    from fstopt.contact.spatial import wheel_rail_forces
    from fstopt.dynamics import loop

    sc = Scenario(train={"cars": [{"preset": "a_type_motor"}], "speed": "80 km/h", "model": "spatial"},
                  track={"preset": "seed_fst", "support": "rigid"},
                  solver={"duration": 0.3, "record_length": 10.0, "lead": 5.0})
    system, _ = prepare(sc)
    Veh = system.Veh
    x = static_state(system)
    v = np.zeros_like(x)
    rng = np.random.default_rng(5)
    for c, scale in ((0, 0.02), (2, 0.01), (3, 0.005)):  # lateral, roll and yaw rates: the creepages are not zero
        v[Veh.ws_dofs[:, c]] = scale * rng.standard_normal(Veh.n_wheelsets)
    x[Veh.ws_dofs[:, 0]] += 2e-3 * rng.standard_normal(Veh.n_wheelsets)
    _, W = system.forces(0.0, x, v)
    rv = W.rail_v.copy()
    rv[:, :, :] += 1e-3 * rng.standard_normal(rv.shape)  # the law reads all three rates here
    W.rail_v[:] = rv
    loop.contact_forces(Veh.law, W.ws_q, W.ws_v, W.rail_q, W.rail_v, W.irr, W.irr_rate, Veh.params, W.wheel_force,
                        W.rail_force, W.record)
    loop._creep_jacobian(W, Veh)
    eps = 1e-7
    ref = np.zeros_like(W.drf)
    for c in range(3):
        out = []
        for sign in (1.0, -1.0):
            r2 = rv.copy()
            r2[:, :, c] += sign * eps
            wf, rf, rec = np.zeros_like(W.wheel_force), np.zeros_like(W.rail_force), np.zeros((rv.shape[0], 2, 7))
            wheel_rail_forces(W.ws_q, W.ws_v, W.rail_q, r2, W.irr, W.irr_rate, Veh.params, wf, rf, rec)
            out.append(rf)
        ref[c] = (out[0] - out[1]) / (2 * eps)
    assert np.abs(ref).max() > 1e5  # the creep damping on the rail head: N/(m/s)
    assert np.max(np.abs(W.drf - ref)) < 1e-3 * np.abs(ref).max()
