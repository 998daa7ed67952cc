"""Running a study: every missing case, in parallel, each stored as soon as it finishes.

Timing of a case (seconds)
--------------------------
A case's own time is ``compute_s``: the simulate call, in the worker. Everything
else it costs is overhead, in these parts, in the order they happen:

``prepare_s``   the runner serialising the scenario and the case's metadata to plain data
``dispatch_s``  from the moment the case could start (handed to the executor and a
                worker free) to its start in the worker: pickling, transfer, and for a
                worker's first case the worker process starting
``setup_s``     in the worker before the simulate call: imports, validating the scenario
``finish_s``    in the worker after it: the summary, writing the band table
``commit_s``    writing the record atomically (temporary file, fsync, rename)
``return_s``    from the worker's end of the case to the record being back in the runner

``overhead_s`` is their sum. Equivalently, it is the time from the moment the case
could start to its record being back in the runner, plus ``prepare_s``, minus
``compute_s``. Waiting for a free worker, ``queue_s``, is not overhead: it is the
other cases' time. ``dispatch_s``, ``queue_s`` and ``return_s`` compare the
runner's clock with the worker's, which is exact on one machine and as good as the
clocks' agreement on a cluster. ``return_s`` of a case and ``dispatch_s`` of the
next one on the same worker can both hold a little of the same pickling: the sum
errs on the high side. A worker's first case also carries one-time costs: the
process start in ``dispatch_s``, the first imports in ``setup_s``, and in
``compute_s`` the stage modules' imports and numba compilation (the pipeline
imports a stage when it first runs it). The median and the maximum over the
cases tell the steady cost from these.

The record written by the worker holds the parts known when it is written (all
but ``commit_s`` and ``return_s``); the runner completes them and writes the
whole table of the sweep to ``sweep_timing.json`` in the study's store.
"""

from __future__ import annotations

import statistics
import threading
import time
import traceback
from pathlib import Path
from typing import Any, Callable

from ..errors import EXIT_CASES_FAILED, EXIT_OK
from .definition import Case, Study
from .store import ResultsStore, default_root

OVERHEAD_PARTS = ("prepare_s", "dispatch_s", "setup_s", "finish_s", "commit_s", "return_s")

# Per worker thread (a worker process has one): when its previous case ended, on the
# wall clock. A case handed over before that waited in the queue until then.
_worker = threading.local()


def _run_case(scenario_data: dict, meta: dict, stage: str, keep_bands: bool, store_root: str,
              handover: dict | None = None, simulate: Callable | None = None) -> dict:
    """Run one case in a worker and store it there; returns the record (without tables).

    Takes plain data only, so that it pickles to any worker or cluster. ``handover``
    is the runner's ``prepare_s`` and its wall-clock time ``dispatched_at``;
    ``simulate`` replaces :func:`fstopt.pipeline.simulate` (it must pickle too).
    """
    started_at = time.time()
    t_in = time.perf_counter()
    handover = handover or {"prepare_s": 0.0, "dispatched_at": started_at}
    dispatched_at = handover["dispatched_at"]
    # The case could start once handed over and once this worker had finished its previous case.
    free_at = max(dispatched_at, getattr(_worker, "last_end", dispatched_at))

    from .. import __version__
    from ..config.scenario import Scenario

    if simulate is None:
        from ..pipeline import simulate

    store = ResultsStore(store_root)
    record: dict[str, Any] = {**meta, "fstopt_version": __version__, "stage": stage}
    t0 = time.perf_counter()
    t_sim = t_sim_end = None
    bands = None
    try:
        scenario = Scenario.model_validate(scenario_data)
        t_sim = time.perf_counter()
        try:
            result = simulate(scenario, stages=stage, progress=False)
        finally:
            t_sim_end = time.perf_counter()
        record["summary"] = result.summary()
        record["status"] = "ok"
        if keep_bands and result.levels is not None:
            bands = result.levels
    except Exception as exc:  # one failing case must not stop the others
        record["status"] = "failed"
        record["error"] = f"{type(exc).__name__}: {exc}"
        record["traceback"] = traceback.format_exc(limit=8)
    record["wall_time_s"] = time.perf_counter() - t0
    if bands is not None:
        store.write_bands(record["case_hash"], bands)
    t_commit = time.perf_counter()
    if t_sim is None:  # the scenario did not validate: no simulate call
        t_sim = t_sim_end = t_commit
    record["timing"] = {
        "prepare_s": handover["prepare_s"],
        "queue_s": free_at - dispatched_at,
        "dispatch_s": max(0.0, started_at - free_at),  # never below 0 when the clocks differ a little
        "setup_s": t_sim - t_in,
        "compute_s": t_sim_end - t_sim,
        "finish_s": t_commit - t_sim_end,
    }
    store.write_record(record)
    commit_s = time.perf_counter() - t_commit
    _worker.last_end = ended_at = time.time()
    return {**record, "timing": {**record["timing"], "commit_s": commit_s, "ended_at": ended_at}}


def _received(record: dict) -> dict:
    """The runner's side of a returned record: ``return_s`` and the total ``overhead_s``."""
    timing = dict(record["timing"])
    timing["return_s"] = max(0.0, time.time() - timing.pop("ended_at"))
    timing["overhead_s"] = sum(timing[k] for k in OVERHEAD_PARTS)
    return {**record, "timing": timing}


def timing_summary(cases: list[dict]) -> dict[str, float]:
    """Medians and maxima of the compute time and overhead of the successful cases in a sweep's timing table."""
    ok = [c for c in cases if c.get("status") == "ok"]
    if not ok:
        return {}
    compute = [c["compute_s"] for c in ok]
    overhead = [c["overhead_s"] for c in ok]
    share = [c["overhead_s"] / c["compute_s"] * 100 for c in ok if c["compute_s"] > 0]
    out = {
        "cases": len(ok),
        "compute_median_s": statistics.median(compute),
        "overhead_median_s": statistics.median(overhead),
        "overhead_max_s": max(overhead),
    }
    if share:
        out.update(overhead_median_pct=statistics.median(share), overhead_max_pct=max(share))
    return out


def _pct(value: float) -> str:
    return f"{value:.2g} %" if value < 10 else f"{value:.0f} %"


def _prepare_site(cases: list[Case], stage: str) -> None:
    """Build every site model the cases need, once each and one after the other, before the cases,
    so that the workers read them from the cache (a study over the slab length needs one per
    length: built inside the cases, two workers could build the same one at once)."""
    from ..pipeline import STAGES

    if STAGES.index(stage) < STAGES.index("site"):
        return
    try:
        from ..site import build_site
        from ..site.model import site_hash, track_support_layout
    except ImportError:
        return  # the pipeline will say the stage is missing, case by case
    seen = set()
    for case in cases:
        scenario = case.scenario
        if scenario.site is None:
            continue
        try:
            key = site_hash(scenario.site, track_support_layout(scenario.site, scenario.track))
        except Exception:
            continue  # an input the site refuses: that case fails on its own, with its message
        if key not in seen:
            seen.add(key)
            build_site(scenario.site, scenario.track, progress=True)


def run_study(
    study: Study,
    *,
    workers: int | None = None,
    backend: str | None = None,
    scheduler: str | None = None,
    results_dir: str | Path | None = None,
    progress: bool = True,
    cli: bool = False,
    simulate: Callable | None = None,
):
    """Run the study's missing cases; return the :class:`ResultsStore` (or an exit code with ``cli``).

    Parameters
    ----------
    study
        From :func:`fstopt.load_study`.
    workers, backend, scheduler
        Override the study's execution settings. ``backend="dask"`` with a
        scheduler address sends the cases to that Dask cluster.
    results_dir
        Folder holding the stores of all studies (default ``results``, or the
        environment variable ``FSTOPT_RESULTS``).
    simulate
        What each case runs instead of :func:`fstopt.pipeline.simulate` (a stand-in
        of the same signature, importable by the workers); for tests.
    """
    import joblib
    from tqdm.auto import tqdm

    ex = study.spec.execution
    workers = workers or ex.workers
    backend = backend or ex.backend
    scheduler = scheduler or ex.scheduler
    stage = ex.stage
    keep_bands = "bands" in study.spec.outputs
    store = ResultsStore(default_root(study.name, results_dir))

    todo: list[Case] = [c for c in study.cases if not store.has(c.hash, stage=stage)]
    reused = len(study.cases) - len(todo)
    t_site = time.perf_counter()
    if todo:
        _prepare_site(todo, stage)
    site_s = time.perf_counter() - t_site

    def tasks():
        # A generator: joblib takes each case when it hands it to the executor, so
        # ``dispatched_at`` is that moment, not the start of the sweep.
        for c in todo:
            t = time.perf_counter()
            data = c.scenario.model_dump(mode="json")
            meta = {"case_index": c.index, "case_hash": c.hash, "parameters": c.parameters,
                    "parameters_si": c.parameters_si(), "study": study.name}
            handover = {"prepare_s": time.perf_counter() - t, "dispatched_at": time.time()}
            yield joblib.delayed(_run_case)(data, meta, stage, keep_bands, str(store.root), handover, simulate)

    failed = 0
    timings = []
    bar = tqdm(total=len(study.cases), initial=reused, desc=study.name, unit="case", disable=not progress)
    bar.set_postfix(cached=reused, failed=0)
    if backend == "dask":
        context = _dask_context(scheduler, workers)
    else:
        context = joblib.parallel_config(backend="loky", n_jobs=workers, inner_max_num_threads=1)
    t_cases = time.perf_counter()
    with context:
        runner = joblib.Parallel(n_jobs=workers if backend != "dask" else -1, return_as="generator_unordered")
        for record in runner(tasks()):
            record = _received(record)
            timings.append({"case_index": record["case_index"], "case_hash": record["case_hash"],
                            "status": record["status"], **record["timing"]})
            failed += record["status"] != "ok"
            bar.update(1)
            bar.set_postfix(cached=reused, failed=failed)
    cases_wall_s = time.perf_counter() - t_cases
    bar.close()
    if todo:
        # One small file per sweep, written after the cases: no cost to any of them.
        store.write_sweep_timing({
            "study": study.name, "workers": workers, "backend": backend, "stage": stage,
            "site_s": site_s, "cases_wall_s": cases_wall_s, "reused": reused,
            "summary": timing_summary(timings),
            "cases": sorted(timings, key=lambda t: t["case_index"]),
        })

    if cli:
        done = len(todo) - failed
        print(f"{study.name}: {done} computed, {reused} reused, {failed} failed; results in {store.root}")
        summary = timing_summary(timings)
        if summary:
            pct = (f" ({_pct(summary['overhead_median_pct'])}, max {_pct(summary['overhead_max_pct'])})"
                   if "overhead_median_pct" in summary else "")
            print(f"  timing: compute {summary['compute_median_s']:.3g} s per case (median); overhead "
                  f"{summary['overhead_median_s']:.3g} s median, {summary['overhead_max_s']:.3g} s max{pct}; "
                  f"cases {cases_wall_s:.1f} s on {workers} worker{'s' if workers != 1 else ''}, "
                  f"site model {site_s:.1f} s; per case in {store.sweep_timing_path.name}")
        if failed:
            for rec in store.records():
                if rec["status"] != "ok":
                    print(f"  case {rec['case_index']} failed: {rec['error']}")
            return EXIT_CASES_FAILED
        return EXIT_OK
    return store


def _dask_context(scheduler: str | None, workers: int):
    """joblib's Dask backend on the cluster at ``scheduler`` (or a local cluster)."""
    import joblib

    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        from ..errors import NotBuiltError

        raise NotBuiltError("the Dask backend needs dask[distributed] installed") from None
    if scheduler:
        client = Client(scheduler)
    else:
        client = Client(LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None))
    return _ClientScope(client, joblib.parallel_config(backend="dask"))


class _ClientScope:
    def __init__(self, client, inner):
        self.client, self.inner = client, inner

    def __enter__(self):
        return self.inner.__enter__()

    def __exit__(self, *exc):
        try:
            return self.inner.__exit__(*exc)
        finally:
            cluster = getattr(self.client, "cluster", None)
            self.client.close()
            if cluster is not None:
                cluster.close()
