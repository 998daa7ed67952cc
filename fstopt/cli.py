"""The ``fstopt`` command: simulate, sweep, results, fit, optimise, check, presets.

Exit codes: 0 done; 1 a computation failed; 2 bad input (the message names the
file and the field); 3 the capability is not built yet; 4 a sweep finished with
failed cases.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .errors import (
    EXIT_FAILED,
    EXIT_INPUT,
    EXIT_NOT_BUILT,
    EXIT_OK,
    InputError,
    NotBuiltError,
    SimulationError,
)


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fstopt",
        description="Metro-train-induced building vibration above subway tunnels, and floating-slab-track "
        "design against JGJ/T 170-2009.",
        epilog="Quantities in files and in --set accept SI numbers or strings with units, e.g. '80 km/h', '30 MN/m'.",
    )
    p.add_argument("--version", action="version", version=f"fstopt {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    s = sub.add_parser("simulate", help="run one scenario through the coupled pipeline",
                       description="Run one scenario: irregularity, train-track dynamics, site, floor "
                       "accelerations and vibration levels. Writes tables, figures and summary.json.")
    s.add_argument("file", help="scenario YAML file (e.g. studies/paper_hotel.yaml)")
    s.add_argument("--stage", choices=["irregularity", "track", "site", "receivers", "levels"], default="levels",
                   help="stop after this stage (default: levels, the whole chain)")
    s.add_argument("--set", action="append", default=[], metavar="PATH=VALUE",
                   help="override a field by its dotted path, e.g. --set train.speed='140 km/h' (repeatable)")
    s.add_argument("--out", default=None, metavar="DIR",
                   help="results folder (default: results/<scenario name>)")
    s.add_argument("--no-progress", action="store_true", help="no progress bars")

    w = sub.add_parser("sweep", help="run a parameter study in parallel into a results store",
                       description="Run every case of a study file; finished cases are stored atomically and "
                       "reused when the command is run again.")
    w.add_argument("study", help="study YAML file (e.g. studies/speed.yaml)")
    w.add_argument("--workers", type=int, default=None, help="parallel worker processes (default: the study's)")
    w.add_argument("--backend", choices=["local", "dask"], default=None, help="execution backend")
    w.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address (with --backend dask)")

    r = sub.add_parser("results", help="tables of a study's stored results",
                       description="Print or export the results of a study: one row per case.")
    r.add_argument("study", help="study YAML file")
    r.add_argument("--csv", default=None, metavar="FILE", help="write the table as CSV")
    r.add_argument("--parquet", default=None, metavar="FILE", help="write the table as Parquet")
    r.add_argument("--plots", default=None, metavar="DIR",
                   help="write figures: each metric against the swept parameters, parallel coordinates, "
                   "sensitivity ranking (sampled studies)")
    r.add_argument("--metric", default=None, help="metric for the figures (default: VL_max if present)")

    f = sub.add_parser("fit", help="fit a surrogate model from a study",
                       description="Fit a reduced modal or data-fit surrogate from a study's results.")
    f.add_argument("study", help="study YAML file")

    o = sub.add_parser("optimise", help="choose FST parameters that meet the limits",
                       description="Optimise FST parameters on a surrogate, draw the Pareto front and check the "
                       "picks with the full model.")
    o.add_argument("study", nargs="?", default=None, help="study YAML file (default: the shipped surrogate)")

    c = sub.add_parser("check", help="validate a scenario or study file and print the resolved values",
                       description="Validate a scenario or study file; print every resolved value in SI with its "
                       "unit (for a study: the cases it would run).")
    c.add_argument("file", help="scenario or study YAML file")
    c.add_argument("--set", action="append", default=[], metavar="PATH=VALUE", help="override a field (scenarios)")

    sub.add_parser("presets", help="list the named presets and their sources",
                   description="List every named preset (vehicles, track, soil, spectra, ...) with its source.")
    return p


def _cmd_check(args) -> int:
    from .config.describe import describe
    from .config.loader import parse_set_options, read_yaml, scenario_from_dict
    from .study.definition import is_study, study_from_dict

    data = read_yaml(args.file)
    if is_study(data):
        if args.set:
            raise InputError("--set applies to scenario files; edit the study's parameters instead")
        from .study.store import ResultsStore, default_root

        study = study_from_dict(data, source=args.file)
        store = ResultsStore(default_root(study.name))
        stored = [c for c in study.cases if store.has(c.hash, stage=study.spec.execution.stage)]
        print(f"study {study.name!r}: {len(study.cases)} cases, sampler {study.spec.sampler.kind}, "
              f"{len(stored)} already in {store.root}")
        for case in study.cases:
            params = ", ".join(f"{k}={_show(v)}" for k, v in case.parameters.items())
            mark = "stored" if case in stored else "to run"
            print(f"  case {case.index:>3}  {case.hash}  {mark:<7} {params}")
        print(_estimate(store, len(study.cases) - len(stored), study.spec.execution.workers))
        site_line = _site_cache_line([c for c in study.cases if c not in stored])
        if site_line:
            print(site_line)
        print("\nbase scenario (case 0):")
        print(describe(study.cases[0].scenario))
        return EXIT_OK
    scenario = scenario_from_dict(data, set=parse_set_options(args.set), source=args.file)
    print(f"scenario {scenario.name!r} is valid (case hash {scenario.case_hash()})")
    print(describe(scenario))
    return EXIT_OK


def _show(value) -> str:
    """A parameter value for people: "74.17410905817312 km / h" -> "74.174 km/h"."""
    if isinstance(value, float):
        return f"{value:.5g}"
    if isinstance(value, str):
        head, _, unit = value.partition(" ")
        try:
            return f"{float(head):.5g} {unit.replace(' ', '')}".strip()
        except ValueError:
            return value
    return str(value)


def _estimate(store, n_todo: int, workers: int) -> str:
    """Estimated time from this study's stored cases (the only honest basis there is).

    Per case: the median compute time (the simulate call) of the stored records,
    or their whole wall time for records written before cases were timed. The
    cases run in rounds of ``workers``; a site model not yet in the cache is extra.
    """
    import math
    import statistics

    if n_todo == 0:
        return "nothing to run: every case is stored"
    records = [r for r in store.records() if r.get("status") == "ok"]
    timed = [r["timing"]["compute_s"] for r in records if "compute_s" in r.get("timing", {})]
    older = [r["wall_time_s"] for r in records if "compute_s" not in r.get("timing", {}) and "wall_time_s" in r]
    if not timed and not older:
        return f"{n_todo} cases to run; time estimate available once a case of this study has run"
    per_case = statistics.median(timed + older)
    if not older:
        source = f"median compute time of {len(timed)} stored cases"
    elif not timed:
        source = f"median wall time of {len(older)} stored cases"
    else:
        source = f"median time of {len(timed) + len(older)} stored cases ({len(older)} of them older records: wall time)"
    workers = max(workers, 1)
    rounds = math.ceil(n_todo / workers)
    total = per_case * rounds
    about = f"{total / 60:.1f} min" if total >= 60 else f"{total:.2g} s"
    return (f"{n_todo} cases to run: about {about} on {workers} worker{'s' if workers != 1 else ''} "
            f"({rounds} round{'s' if rounds != 1 else ''} of {per_case:.3g} s, the {source}; a site model not in the cache is extra)")


def _cmd_presets(args) -> int:
    from .config.presets import catalogue

    section = None
    for entry in catalogue():
        if entry.section != section:
            section = entry.section
            print(f"\n{section}")
        print(f"  {entry.name:<20} {entry.source}")
    return EXIT_OK


def _cmd_simulate(args) -> int:
    from .config.loader import load_scenario, parse_set_options
    from .pipeline import simulate

    from .io import atomic_directory

    scenario = load_scenario(args.file, set=parse_set_options(args.set))
    result = simulate(scenario, stages=args.stage, progress=not args.no_progress)
    out = Path(args.out) if args.out else Path("results") / scenario.name
    other = None
    if scenario.compare and result.assessment is not None:
        # the comparison case (the seed's Fig. 9): run it too, then write both at once
        other = simulate(scenario.compared(), stages=args.stage, progress=not args.no_progress)
    with atomic_directory(out) as tmp:
        result.write_into(tmp)
        if other is not None:
            (tmp / "compare").mkdir()
            other.write_into(tmp / "compare")
            from .plots.levels import plot_comparison

            labels = (_case_label(scenario, scenario.compare), _case_label(other.scenario, scenario.compare))
            plot_comparison(result.assessment, other.assessment, labels=labels).savefig(tmp / "comparison.png", dpi=120)
    summary = result.summary()
    for key, value in summary.items():
        if isinstance(value, float):
            print(f"{key:<40} {value:.6g}")
        elif not isinstance(value, (dict, list)):
            print(f"{key:<40} {value}")
    if result.assessment is not None:
        print(_floor_table(result.assessment, summary))
    if other is not None:
        print(f"\ncomparison case {_case_label(other.scenario, scenario.compare)} (results in {out / 'compare'}):")
        print(_floor_table(other.assessment, other.summary()))
        print(f"comparison figure: {out / 'comparison.png'}")
    print(f"results written to {out}")
    return EXIT_OK


def _site_cache_line(cases) -> str | None:
    """Which site models the cases to run need and whether the cache already holds them."""
    try:
        from .site.cache import cache_folder
        from .site.model import site_hash, track_support_layout
    except ImportError:
        return None
    needed = {}
    for case in cases:
        sc = case.scenario
        if sc.site is None:
            continue
        try:
            needed.setdefault(site_hash(sc.site, track_support_layout(sc.site, sc.track)), case.index)
        except Exception:
            continue  # that case's own run will say what is wrong
    if not needed:
        return None
    folder = cache_folder()
    cached = [h for h in needed if folder is not None and (folder / f"site-{h}.npz").is_file()]
    missing = [h for h in needed if h not in cached]
    text = (f"site models: {len(needed)} needed, {len(cached)} in the cache ({folder})")
    if missing:
        text += (f"; {len(missing)} to build before the cases: {', '.join(missing)} (the shipped seed_hotel site "
                 "takes about 5 minutes and 6.4 GB on 2 cores)")
    return text


def _case_label(scenario, paths) -> str:
    """The values a comparison changes, for people: "train.speed 80 km/h"."""
    parts = []
    for path in paths:
        node = scenario.model_dump()
        for key in path.split("."):
            node = node[int(key)] if isinstance(node, list) else node.get(key) if isinstance(node, dict) else None
        if path.endswith("speed") and isinstance(node, (int, float)):
            text = f"{node * 3.6:.4g} km/h"
        else:
            text = _show(node)
        parts.append(text if len(paths) == 1 else f"{path} {text}")
    return ", ".join(parts)


def _floor_table(assessment, summary: dict) -> str:
    """The verdict a designer reads first: per floor the worst receiver, its level, band and margin."""
    table = assessment.floor_summary()
    key = assessment.info["level_key"]
    lines = [f"\n{assessment.config.standard} zone {assessment.config.zone} {assessment.config.period}: "
             f"{key.replace('_dB', '')} per floor (worst receiver)"]
    lines.append(f"  {table.index.name:<8} {'receiver':<12} {'level dB':>9} {'band Hz':>8} {'limit dB':>9} "
                 f"{'margin dB':>10}  verdict")
    for idx, row in table.iterrows():
        verdict = "pass" if row["pass"] else "FAIL"
        lines.append(f"  {str(idx):<8} {str(row['receiver']):<12} {row['level_dB']:9.1f} {row['worst_band_Hz']:8.3g} "
                     f"{row['limit_dB']:9.1f} {row['margin_dB']:10.1f}  {verdict}")
    unresolved = summary.get("unresolved_bands_Hz") or []
    if unresolved:
        lines.append(f"  bands above {summary['resolved_up_to_Hz']:.3g} Hz ({len(unresolved)} bands) are not resolved "
                     f"by the site model; over the resolved bands the least margin is "
                     f"{summary['margin_resolved_bands_dB']:.1f} dB")
    return "\n".join(lines)


def _cmd_sweep(args) -> int:
    from .study.definition import load_study

    study = load_study(args.study)
    try:
        from .study.runner import run_study
    except ImportError:
        print(f"study {study.name!r}: {len(study.cases)} valid cases would run:", file=sys.stderr)
        for case in study.cases:
            params = ", ".join(f"{k}={v}" for k, v in case.parameters.items())
            print(f"  case {case.index:>3}  {params}", file=sys.stderr)
        raise NotBuiltError("parallel sweep execution is not built yet: nothing was run") from None
    return run_study(study, workers=args.workers, backend=args.backend, scheduler=args.scheduler, cli=True)


def _cmd_results(args) -> int:
    from .study.definition import load_study
    from .study.store import ResultsStore, default_root

    study = load_study(args.study)
    store = ResultsStore(default_root(study.name))
    table = store.table()
    if table.empty:
        raise InputError(f"no stored results for study {study.name!r} in {store.root}; run 'fstopt sweep' first",
                         source=args.study)
    if args.csv:
        table.to_csv(args.csv)
    if args.parquet:
        table.to_parquet(args.parquet)
    if args.plots:
        _study_plots(study, table, Path(args.plots), args.metric)
    print(table.to_string())
    return EXIT_OK


def _study_plots(study, table, out: Path, metric: str | None) -> None:
    from .plots.study import plot_metric_vs_parameters, plot_parallel_coordinates, plot_sensitivity
    from .study.sensitivity import first_order_indices

    params = list(study.spec.parameters)
    numeric = [c for c in table.columns if c not in params and table[c].dtype.kind in "fi" and c != "case"]
    if metric is None:
        preferred = [c for c in numeric if c.lower().startswith("vlmax")]
        metric = (preferred or numeric or [None])[0]
    if metric is None or metric not in table:
        raise InputError(f"no metric {metric!r} in the results; available: {', '.join(numeric)}")
    out.mkdir(parents=True, exist_ok=True)
    limit = table["limit_dB"].iloc[0] if "limit_dB" in table and metric.lower().startswith("vlmax") else None
    from .config.describe import resolved_values

    units = {path: unit for path, _, unit in resolved_values(study.cases[0].scenario) if path in params}
    plot_metric_vs_parameters(table, params, metric, limit=limit, units=units).savefig(
        out / "metric_vs_parameters.png", dpi=120)
    if len(params) > 1:
        plot_parallel_coordinates(table, params, metric).savefig(out / "parallel_coordinates.png", dpi=120)
    if study.spec.sampler.kind in ("lhs", "sobol") and len(table) >= 8:
        indices = first_order_indices(table, params, metric)
        plot_sensitivity(indices, metric).savefig(out / "sensitivity.png", dpi=120)
        indices.to_csv(out / "sensitivity.csv")


def _cmd_fit(args) -> int:
    raise NotBuiltError("surrogate fitting is not built yet")


def _cmd_optimise(args) -> int:
    raise NotBuiltError("optimisation is not built yet")


COMMANDS = {
    "check": _cmd_check,
    "presets": _cmd_presets,
    "simulate": _cmd_simulate,
    "sweep": _cmd_sweep,
    "results": _cmd_results,
    "fit": _cmd_fit,
    "optimise": _cmd_optimise,
}


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return COMMANDS[args.command](args)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except NotBuiltError as exc:
        print(f"not built yet: {exc}", file=sys.stderr)
        return EXIT_NOT_BUILT
    except SimulationError as exc:
        print(f"simulation failed: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into head or less that closed early
        sys.stderr.close()
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
