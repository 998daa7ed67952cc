"""Wall time of the train-track loop per simulated second, for the seed paper's case and smaller ones.

The paper case: the 8-car A-type train (6M + 2T) at 80 km/h on the Table 2
floating-slab track, full pass-by track length and modes (the defaults of
fstopt.dynamics.plan), Δt = 1e-4 s. A short run is timed after a warm-up run
that compiles the loop, so the figure is the steady cost of a step.

Usage: python benchmarks/track_speed.py [--model spatial|vertical|moving_force] [--cars 8]
       [--seconds 0.5] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from fstopt.config.scenario import Scenario
from fstopt.dynamics import prepare
from fstopt.dynamics.assembly import make_recorder
from fstopt.dynamics.run import integrate
from fstopt.dynamics.simulate import with_creep_step
from fstopt.dynamics.static import quasi_static_start


def scenario(model: str, n_cars: int, speed: str = "80 km/h") -> Scenario:
    if n_cars == 1:
        cars = [{"preset": "a_type_motor"}]
    else:
        cars = [{"preset": "a_type_trailer"}] + [{"preset": "a_type_motor"}] * (n_cars - 2) + [{"preset": "a_type_trailer"}]
    return Scenario(train={"cars": cars, "speed": speed, "model": model}, track={"preset": "seed_fst"})


def measure(model: str, n_cars: int, seconds: float, dt: float = 1e-4) -> dict:
    t0 = time.perf_counter()
    system, plan = prepare(scenario(model, n_cars))
    system = with_creep_step(system, dt)  # as a run integrates it (the implicit creep step included)
    t_prepare = time.perf_counter() - t0
    t0 = time.perf_counter()
    x0, v0 = quasi_static_start(system)
    t_static = time.perf_counter() - t0
    tr = system.track
    stride = 5
    first = int(np.searchsorted(tr.fastener_x_m, plan.record_start_m))
    last = int(np.searchsorted(tr.fastener_x_m, plan.record_end_m))
    s0 = int(round(plan.record_start_m / tr.slab.length_m))
    n_slabs = int(round((plan.record_end_m - plan.record_start_m) / tr.slab.length_m))
    n = int(round(seconds / dt / stride)) * stride

    def recorder(n_steps):
        return make_recorder(system, n_steps // stride, stride, (first, last - first), (s0, n_slabs),
                             plan.rail_points_m, plan.slab_points_m)

    t0 = time.perf_counter()
    integrate(system, x0, v0, dt, 10 * stride, recorder(10 * stride))  # compile (or load) the loop
    t_compile = time.perf_counter() - t0
    t0 = time.perf_counter()
    integrate(system, x0, v0, dt, n, recorder(n))
    wall = time.perf_counter() - t0
    return {
        "model": model, "cars": n_cars, "track_length_m": plan.track_length_m, "n_fasteners": tr.n_fasteners,
        "n_rail_modes": tr.n_modes, "n_slabs": tr.n_slabs, "n_slab_modes": tr.n_slab_modes,
        "n_wheelsets": system.vehicle.n_wheelsets, "n_dof": system.n_total, "time_step_s": dt,
        "simulated_s": n * dt, "full_pass_by_s": plan.duration_s, "wall_loop_s": wall,
        "wall_s_per_simulated_s": wall / (n * dt), "us_per_step": wall / n * 1e6, "prepare_s": t_prepare,
        "static_start_s": t_static, "first_call_s": t_compile,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="spatial", choices=["spatial", "vertical", "moving_force", "sprung_mass"])
    ap.add_argument("--cars", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=0.5, help="simulated seconds timed")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    out = measure(args.model, args.cars, args.seconds)
    for k, v in out.items():
        print(f"{k:26s} {v:.4g}" if isinstance(v, float) else f"{k:26s} {v}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
