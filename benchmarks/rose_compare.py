"""fstopt against the ROSE half-car case (rose_half_car.yaml): agreement and speed.

ROSE (Newmark, Δt = 1e-4 s, about 20 s of wall time per simulated second)
gives a rail deflection at x = 60 m between −3.893 and +0.220 mm (up
positive), a mean contact force of 62.8 kN and a largest fastener force of
18.9 kN.

Usage: python benchmarks/rose_compare.py [--json out.json] [--set path=value ...]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import fstopt
from fstopt.dynamics import simulate_track

HERE = Path(__file__).resolve().parent
ROSE = {"rail_min_mm": -3.893, "rail_max_mm": 0.220, "mean_contact_kN": 62.8, "max_fastener_kN": 18.9,
        "wall_s_per_simulated_s": 20.0}


def run(overrides: dict) -> dict:
    path = HERE / "rose_half_car.yaml"
    warm = dict(overrides, **{"solver.duration": "0.01 s"})
    simulate_track(fstopt.load_scenario(path, set=warm), progress=False)  # compile outside the timing
    scenario = fstopt.load_scenario(path, set=overrides or None)
    t0 = time.perf_counter()
    res = simulate_track(scenario, progress=False)
    wall = time.perf_counter() - t0
    ds = res.dataset
    w = -ds["rail_displacement"].isel(rail=0, rail_point=0).values * 1e3  # ROSE: up positive
    f = ds["fastener_force"].isel(rail=0).values
    t = ds["time"].values
    x_f = ds["fastener_x_m"].values
    # the passage over x = 50…70 m, clear of the start: the steady largest fastener force
    steady = f[(x_f > 50) & (x_f < 70)].max()
    out = {
        "rail_min_mm": float(w.min()),
        "rail_max_mm": float(w.max()),
        "mean_contact_kN": float(ds["vertical_force"].values.mean() / 1e3),
        "max_fastener_kN": float(f.max() / 1e3),
        "max_fastener_time_s": float(t[np.unravel_index(np.argmax(f), f.shape)[1]]),
        "max_fastener_steady_kN": float(steady / 1e3),
        "n_rail_modes": int(ds.attrs["n_rail_modes"]),
        "time_step_s": float(ds.attrs["time_step_s"]),
        "wall_s_total": wall,
        "wall_s_loop": float(ds.attrs["wall_time_loop_s"]),
        "wall_s_per_simulated_s": float(ds.attrs["wall_s_per_simulated_s"]),
    }
    out["speedup_vs_rose"] = ROSE["wall_s_per_simulated_s"] / max(wall / float(ds.attrs["duration_s"]), 1e-12)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="write the numbers here")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    args = ap.parse_args(argv)
    overrides = dict(item.split("=", 1) for item in args.set)
    out = run(overrides)
    # the same case started from the static state at rest (no bowl velocities): the start-up
    # transient then carries the largest fastener force, as in codes that start that way
    rest = run({**overrides, "solver.start": "rest"})
    out["rest_start"] = {k: rest[k] for k in ("rail_min_mm", "rail_max_mm", "mean_contact_kN", "max_fastener_kN",
                                              "max_fastener_time_s", "max_fastener_steady_kN")}
    print(f"{'quantity':28s} {'fstopt':>10s} {'ROSE':>10s} {'diff':>8s} {'rest start':>11s} {'diff':>8s}")
    for key in ("rail_min_mm", "rail_max_mm", "mean_contact_kN", "max_fastener_kN"):
        diff = (out[key] - ROSE[key]) / abs(ROSE[key]) * 100
        diff_rest = (rest[key] - ROSE[key]) / abs(ROSE[key]) * 100
        print(f"{key:28s} {out[key]:10.4f} {ROSE[key]:10.4f} {diff:7.2f}% {rest[key]:11.4f} {diff_rest:7.2f}%")
    print(f"{'max_fastener_steady_kN':28s} {out['max_fastener_steady_kN']:10.4f} (x = 50…70 m; rest start "
          f"{rest['max_fastener_steady_kN']:.4f})")
    print(f"rest start: largest fastener force at t = {rest['max_fastener_time_s']:.4f} s")
    print(f"largest fastener force at t = {out['max_fastener_time_s']:.4f} s; {out['n_rail_modes']} rail modes, "
          f"Δt = {out['time_step_s']:g} s")
    print(f"wall: {out['wall_s_total']:.2f} s total ({out['wall_s_loop']:.2f} s in the loop) for 2 s simulated: "
          f"{out['speedup_vs_rose']:.0f}× faster than ROSE's 20 s per simulated second")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
