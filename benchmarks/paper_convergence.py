"""Convergence of the track stage of the seed paper's case in the time step and the mode counts.

The case of ``studies/paper_hotel.yaml`` (8-car A-type train, 35-DOF spatial
cars, Table 2 floating-slab track) at 80 km/h, track stage only, one
irregularity sample (the study's seed) for every run, so only the
discretisation changes between runs:

- Δt = 1e-4 s (the default), 5e-5 s and, with the default modes, 2.5e-5 s;
- rail modes per rail and direction: the default at 1e-4 s (2L/d capped by
  stability), about 0.7× and 1.4× of it (1.4× is above what 1e-4 s carries, so
  it runs at 5e-5 s);
- slab modes: free-plate modes up to 250 Hz (the default) and 500 Hz.

Per run: largest fastener force in the recorded zone, wheel/rail vertical force
range, largest rail and slab displacement, Q/P, ΔP/P, the slab's lowest
frequency on its springs, wall time; and the change against the run 'finest'
(Δt = 5e-5 s, 1.4× the rail modes, slab modes to 500 Hz).

Usage (one core is enough; the runs take minutes each):
    OPENBLAS_NUM_THREADS=1 python benchmarks/paper_convergence.py --out results/paper_convergence
    python benchmarks/paper_convergence.py --out results/paper_convergence --table   # table of the runs done

Each run is written to ``<out>/<run>.json`` as it finishes; a run already there
is not repeated, so an interrupted study resumes.
"""

from __future__ import annotations

import argparse
import json
import time
import traceback
from pathlib import Path

from common import machine

import fstopt

STUDY = Path(__file__).resolve().parents[1] / "studies" / "paper_hotel.yaml"
SPEED = "80 km/h"
FINEST = "finest"

# name: (time step [s], rail modes as a factor of the 1e-4 s default, slab max frequency [Hz])
RUNS = {
    "default": (1e-4, None, 250.0),
    FINEST: (5e-5, 1.4, 500.0),
    "dt_5e-5": (5e-5, 1.0, 250.0),
    "rail_0.7x": (1e-4, 0.7, 250.0),
    "slab_500Hz": (1e-4, None, 500.0),
    "rail_1.4x": (5e-5, 1.4, 250.0),
    "dt_2.5e-5": (2.5e-5, 1.0, 250.0),
}

KEYS = {
    "max_fastener_force_N": ("largest fastener force (zone)", 1e-3, "kN"),
    "min_wheel_rail_force_N": ("wheel/rail force, min", 1e-3, "kN"),
    "max_wheel_rail_force_N": ("wheel/rail force, max", 1e-3, "kN"),
    "max_rail_displacement_m": ("rail displacement", 1e3, "mm"),
    "max_slab_displacement_m": ("slab displacement", 1e3, "mm"),
    "Q_over_P_max": ("Q/P", 1.0, ""),
    "wheel_load_reduction_max": ("ΔP/P", 1.0, ""),
}


def default_rail_modes() -> int:
    """The default rail-mode count of the case at Δt = 1e-4 s."""
    from fstopt.dynamics.plan import plan_run
    from fstopt.vehicle.system import build_vehicle

    sc = fstopt.load_scenario(STUDY, set={"train.speed": SPEED, "solver.time_step": 1e-4})
    return plan_run(sc, build_vehicle(sc.train, n_wheels=sc.track.rail_count)).n_modes


def run_one(name: str, n0: int, save: Path | None = None) -> dict:
    from fstopt.track.slab import slab_modes

    dt, factor, slab_hz = RUNS[name]
    overrides = {"train.speed": SPEED, "solver.time_step": dt, "track.slab.max_frequency": slab_hz}
    if factor is not None:
        overrides["solver.rail_modes"] = int(round(factor * n0))
    sc = fstopt.load_scenario(STUDY, set=overrides)
    slab = slab_modes(sc.track.slab)
    out = {"run": name, "time_step_s": dt, "rail_modes_requested": overrides.get("solver.rail_modes"),
           "slab_max_frequency_Hz": slab_hz, "n_slab_modes": slab.n_modes,
           "slab_frequency_Hz": float(slab.natural_frequencies_hz()[0]), "seed": sc.seed}
    t0 = time.perf_counter()
    try:
        result = fstopt.simulate(sc, stages="track", progress=False)
    except Exception as exc:  # a refused step or a diverged run is a result of the study
        out.update({"error": f"{type(exc).__name__}: {exc}", "wall_s": time.perf_counter() - t0})
        traceback.print_exc()
        return out
    wall = time.perf_counter() - t0
    if save is not None:
        result.track.save(save)
    s = result.track.summary()
    attrs = result.track.dataset.attrs
    out.update({k: s[k] for k in KEYS})
    out.update({
        "n_rail_modes": int(s["n_rail_modes"]), "highest_rail_mode_frequency_Hz": s["highest_rail_mode_frequency_Hz"],
        "max_fastener_force_track_N": s["max_fastener_force_track_N"], "max_spring_force_N": s.get("max_spring_force_N"),
        "largest_stable_time_step_s": s.get("largest_stable_time_step_s"), "duration_s": s["duration_s"],
        "wall_s": wall, "wall_track_stage_s": result.timings_s["track"],
        "wall_loop_s": float(attrs["wall_time_loop_s"]), "wall_static_s": float(attrs["wall_time_static_s"]),
    })
    return out


def table(rows: dict[str, dict]) -> str:
    """Markdown table: one row per run, values and the change against the finest run."""
    ref = rows.get(FINEST)
    head = ["run", "Δt", "rail modes", "slab modes (f_max)", "slab f₁"] + [KEYS[k][0] for k in KEYS] + ["wall (loop)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name in RUNS:
        r = rows.get(name)
        if r is None:
            continue
        cells = [name, f"{r['time_step_s']:g} s", str(r.get("n_rail_modes", r.get("rail_modes_requested") or "default")),
                 f"{r['n_slab_modes']} ({r['slab_max_frequency_Hz']:.0f} Hz)", f"{r['slab_frequency_Hz']:.2f} Hz"]
        if "error" in r:
            cells += [r["error"][:80]] + [""] * (len(KEYS) - 1) + [f"{r['wall_s']:.0f} s"]
        else:
            for k, (_, scale, unit) in KEYS.items():
                v = r[k] * scale
                cell = f"{v:.2f}" if unit else f"{v:.3f}"
                if ref is not None and "error" not in ref and name != FINEST and ref[k]:
                    cell += f" ({100 * (r[k] - ref[k]) / abs(ref[k]):+.1f} %)"
                cells.append(cell)
            cells.append(f"{r['wall_s']:.0f} s ({r['wall_loop_s']:.0f} s)")
        lines.append("| " + " | ".join(cells) + " |")
    units = ", ".join(f"{KEYS[k][0]} [{KEYS[k][2]}]" for k in KEYS if KEYS[k][2])
    return "\n".join(lines) + f"\n\nUnits: {units}; in brackets the change against the run '{FINEST}'."


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/paper_convergence")
    parser.add_argument("--runs", nargs="+", choices=list(RUNS), default=list(RUNS))
    parser.add_argument("--table", action="store_true", help="only print the table of the runs already written")
    parser.add_argument("--save", action="store_true", help="also write each run's track response to <out>/<run>/")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not args.table:
        print(machine())
        n0 = default_rail_modes()
        print(f"default rail modes at 1e-4 s: {n0}")
        for name in args.runs:
            path = out / f"{name}.json"
            if path.exists():
                continue
            row = run_one(name, n0, out / name if args.save else None)
            path.write_text(json.dumps(row, indent=2) + "\n")
            print(json.dumps(row), flush=True)
    rows = {p.stem: json.loads(p.read_text()) for p in sorted(out.glob("*.json"))}
    text = table(rows)
    (out / "table.md").write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
