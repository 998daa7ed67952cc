"""Sweep scaling: a study's wall time on 1 and 2 workers, and each case's compute time and overhead.

Usage::

    python benchmarks/sweep_scaling.py [--study studies/speed.yaml] [--workers 1 2] [--json out.json]
        [--limit N] [--speeds "60 km/h" "120 km/h"] [--stage track] [--set solver.track_length="400 m"]

First builds the study's site model, or loads it from the cache (``FSTOPT_CACHE``
or ``.fstopt-cache`` in the working directory), and reports that time on its
own. Then runs ``fstopt sweep`` on the study once per worker count (joblib's
local backend), each in a new process and into a new, empty results folder,
with one BLAS thread per process, so that every case is computed and a worker
is one core. Prints, per worker count: the wall time of the command and of its
cases (from the first case handed to a worker to the last record back), the
speed-up over the first worker count, the median compute time per case (the
simulate call) and the per-case overhead (serialising, dispatch, validation,
summary, storage, return; not the wait for a free worker), median and maximum,
in seconds and as a percentage of the case's compute time. The per-case parts
come from the runner's ``sweep_timing.json``; their definitions are in
:mod:`fstopt.study.runner`.

``--limit``, ``--speeds``, ``--stage`` and ``--set`` make a reduced study for a
quick try; the figures of record come from the study as it is.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import machine  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STAGES = ("irregularity", "track", "site", "receivers", "levels")
PARTS = ("prepare_s", "dispatch_s", "setup_s", "finish_s", "commit_s", "return_s")

# Build the site model of a study's first case, or load it from the cache, in a
# process of its own (the model can take gigabytes the sweeps then need).
SITE_SNIPPET = """
import sys, time
from fstopt.site import build_site
from fstopt.study.definition import load_study
case = load_study(sys.argv[1]).cases[0].scenario
t0 = time.perf_counter()
build_site(case.site, case.track, progress=True)
open(sys.argv[2], "w").write(str(time.perf_counter() - t0))
"""


def _pct(value: float) -> str:
    return f"{value:.2g} %" if value < 10 else f"{value:.0f} %"


def reduced_study(path: Path, out_dir: Path, *, limit=None, speeds=None, stage=None, overrides=()) -> Path:
    """The study at ``path``, optionally cut down, written to ``out_dir`` (its base inlined)."""
    from fstopt.config.loader import parse_set_options, read_yaml, set_path
    from fstopt.study.definition import study_from_dict

    data = read_yaml(path)
    base = data["base"]
    if isinstance(base, str):
        base_path = Path(base) if Path(base).is_absolute() else path.parent / base
        base = read_yaml(base_path)
    for key, value in parse_set_options(list(overrides)).items():
        base = set_path(base, key, value)
    data["base"] = base
    data.setdefault("name", path.stem)
    if speeds:
        data["parameters"]["train.speed"] = {"values": list(speeds)}
    if stage:
        data.setdefault("execution", {})["stage"] = stage
    if limit is not None:
        # The first `limit` cases as a list: same parameter values and seeds, so the same cases.
        cases = study_from_dict(data, source=path).cases[:limit]
        data["parameters"] = {k: {"values": [c.parameters[k] for c in cases]} for k in cases[0].parameters}
        data["sampler"] = {"kind": "list", "seed": data.get("sampler", {}).get("seed", 0)}
    out = out_dir / f"{data['name']}.yaml"
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def run_sweep(study_file: Path, name: str, workers: int, results: Path) -> dict:
    """``fstopt sweep`` in a new process; its wall time and the runner's timing table."""
    env = {**os.environ, "FSTOPT_RESULTS": str(results),
           "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "fstopt", "sweep", str(study_file), "--workers", str(workers),
                        "--backend", "local"], env=env, stdout=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    print(r.stdout, end="")
    if r.returncode not in (0, 4):
        raise SystemExit(f"fstopt sweep with {workers} workers failed (exit {r.returncode})")
    timing = json.loads((results / name / "sweep_timing.json").read_text())
    ok = [c for c in timing["cases"] if c["status"] == "ok"]
    if not ok:
        raise SystemExit(f"no case succeeded with {workers} workers")
    share = [c["overhead_s"] / c["compute_s"] * 100 for c in ok]
    return {
        "workers": workers,
        "command_wall_s": wall,
        "cases_wall_s": timing["cases_wall_s"],
        "site_load_s": timing["site_s"],
        "cases_ok": len(ok),
        "cases_failed": len(timing["cases"]) - len(ok),
        "compute_median_s": statistics.median(c["compute_s"] for c in ok),
        "compute_min_s": min(c["compute_s"] for c in ok),
        "compute_max_s": max(c["compute_s"] for c in ok),
        "overhead_median_s": statistics.median(c["overhead_s"] for c in ok),
        "overhead_max_s": max(c["overhead_s"] for c in ok),
        "overhead_median_pct": statistics.median(share),
        "overhead_max_pct": max(share),
        "parts_median_s": {k: statistics.median(c[k] for c in ok) for k in PARTS},
        "parts_max_s": {k: max(c[k] for c in ok) for k in PARTS},
        "cases": timing["cases"],
    }


def main(argv=None) -> dict:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--study", default=str(ROOT / "studies" / "speed.yaml"), help="study file (default: studies/speed.yaml)")
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="worker counts (default: 1 2)")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="only the study's first N cases")
    p.add_argument("--speeds", nargs="+", default=None, metavar="SPEED",
                   help="replace the swept train speeds, e.g. --speeds '60 km/h' '120 km/h'")
    p.add_argument("--stage", choices=STAGES, default=None, help="last stage of each case (default: the study's)")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="override a field of the base scenario, e.g. --set solver.track_length='400 m'")
    p.add_argument("--json", default=None, metavar="FILE", help="write the numbers to this file")
    args = p.parse_args(argv)

    from fstopt.study.definition import load_study

    source = Path(args.study).resolve()
    reduced = any([args.limit is not None, args.speeds, args.stage, args.set])
    with tempfile.TemporaryDirectory(prefix="fstopt-sweep-") as tmp:
        tmp = Path(tmp)
        study_file = reduced_study(source, tmp, limit=args.limit, speeds=args.speeds, stage=args.stage,
                                   overrides=args.set)
        study = load_study(study_file)
        stage = study.spec.execution.stage
        print(f"machine: {machine()}")
        print(f"study: {source.name}{' (reduced)' if reduced else ''}, {len(study.cases)} cases, stage {stage}")

        site_s = None
        if STAGES.index(stage) >= STAGES.index("site") and study.cases[0].scenario.site is not None:
            subprocess.run([sys.executable, "-c", SITE_SNIPPET, str(study_file), str(tmp / "site_s")], check=True)
            site_s = float((tmp / "site_s").read_text())
            print(f"site model built or loaded from the cache: {site_s:.1f} s (not in the sweeps' figures below)")

        runs = []
        for w in args.workers:
            print(f"\n--- {w} worker{'s' if w != 1 else ''} ---")
            runs.append(run_sweep(study_file, study.name, w, tmp / f"results-{w}"))

    ref = runs[0]
    print(f"\n{'workers':>7} {'command':>9} {'cases':>9} {'speed-up':>8} {'compute':>9} "
          f"{'overhead median':>19} {'overhead max':>19}")
    for run in runs:
        run["speedup"] = ref["cases_wall_s"] / run["cases_wall_s"]
        run["speedup_command"] = ref["command_wall_s"] / run["command_wall_s"]
        print(f"{run['workers']:>7} {run['command_wall_s']:>8.1f}s {run['cases_wall_s']:>8.1f}s "
              f"{run['speedup']:>7.2f}× {run['compute_median_s']:>8.3g}s "
              f"{run['overhead_median_s']:>9.3g}s ({_pct(run['overhead_median_pct']):>6}) "
              f"{run['overhead_max_s']:>9.3g}s ({_pct(run['overhead_max_pct']):>6})")
    print(f"speed-up: on the cases' wall time relative to {ref['workers']} worker(s); command wall time "
          "also holds the process start, imports and the site model's load from the cache")
    print("compute: median over the cases of the simulate call; overhead: see fstopt.study.runner")
    for run in runs:
        parts = ", ".join(f"{k[:-2]} {run['parts_median_s'][k]:.3g}/{run['parts_max_s'][k]:.3g}" for k in PARTS)
        print(f"  {run['workers']} worker(s), overhead parts median/max [s]: {parts}")

    out = {"machine": machine(), "study": str(source.name), "reduced": reduced,
           "reduction": {"limit": args.limit, "speeds": args.speeds, "stage": args.stage, "set": args.set},
           "cases": len(study.cases), "stage": stage, "site_s": site_s, "runs": runs}
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
