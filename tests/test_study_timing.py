"""Sweep timing: each case's compute time and overhead, against stand-in cases of known duration."""

import json
import os
import subprocess
import sys
import time
from types import SimpleNamespace

import pytest
import yaml

from fstopt.cli import _estimate
from fstopt.study.definition import load_study
from fstopt.study.runner import run_study
from fstopt.study.store import ResultsStore

from conftest import ROOT
from test_study_runner import write_study

SIM_S = 0.3  # the stand-in's simulate call
SUMMARY_S = 0.3  # its summary, made after the simulate call: overhead, not compute
RECORD_PARTS = ("prepare_s", "queue_s", "dispatch_s", "setup_s", "compute_s", "finish_s")


def slow_simulate(scenario, stages, progress):
    """Sleeps SIM_S; fails for trains above 30 m/s; its summary takes SUMMARY_S more."""
    time.sleep(SIM_S)
    if scenario.train.speed > 30:
        raise RuntimeError("too fast for the stand-in")

    def summary():
        time.sleep(SUMMARY_S)
        return {"train_speed_m_s": scenario.train.speed}

    return SimpleNamespace(summary=summary, levels=None)


WAIT_S = 1.5  # each case of the two-worker sweep


def sleep_wait_s(scenario, stages, progress):
    time.sleep(WAIT_S)
    return SimpleNamespace(summary=lambda: {}, levels=None)


def test_known_durations_land_in_compute_and_overhead(tmp_path):
    study = load_study(write_study(tmp_path, n_cases=3))  # 40, 90, 140 km/h: the last one fails
    t0 = time.perf_counter()
    store = run_study(study, workers=1, results_dir=tmp_path / "r", progress=False, simulate=slow_simulate)
    wall = time.perf_counter() - t0

    records = {r["case_index"]: r for r in store.records()}
    assert [records[i]["status"] for i in range(3)] == ["ok", "ok", "failed"]
    for rec in records.values():
        assert all(rec["timing"][k] >= 0 for k in RECORD_PARTS)
        # The sleep is inside the simulate call; the summary's sleep is not.
        assert SIM_S <= rec["timing"]["compute_s"] < SIM_S + SUMMARY_S
    for i in (0, 1):
        assert records[i]["timing"]["finish_s"] >= SUMMARY_S

    sweep = store.sweep_timing()
    cases = {c["case_index"]: c for c in sweep["cases"]}
    assert sorted(cases) == [0, 1, 2]
    for i, c in cases.items():
        assert c["commit_s"] >= 0 and c["return_s"] >= 0
        # The documented difference: every part but the compute time and the wait for a worker.
        parts = ("prepare_s", "dispatch_s", "setup_s", "finish_s", "commit_s", "return_s")
        assert c["overhead_s"] == pytest.approx(sum(c[k] for k in parts))
        assert c["overhead_s"] >= (SUMMARY_S if i < 2 else 0.0)
        assert c["queue_s"] < 0.05  # one worker, one case at a time: nothing waits
    # One worker runs the cases one after another within the sweep: their times
    # add up to no more than its wall time, and to at least the sleeps.
    total = sum(c["compute_s"] + c["overhead_s"] for c in cases.values())
    assert 3 * SIM_S + 2 * SUMMARY_S <= total <= wall
    assert sweep["summary"]["cases"] == 2
    assert sweep["summary"]["overhead_median_pct"] >= SUMMARY_S / (SIM_S + SUMMARY_S) * 100


def test_waiting_for_a_free_worker_is_not_overhead(tmp_path):
    study = load_study(write_study(tmp_path, n_cases=4))
    store = run_study(study, workers=2, results_dir=tmp_path / "r", progress=False, simulate=sleep_wait_s)
    cases = sorted(store.sweep_timing()["cases"], key=lambda c: c["queue_s"])
    assert all(c["status"] == "ok" and c["compute_s"] >= WAIT_S for c in cases)
    # Four cases handed to two workers at once: two of them wait for a first case's sleep.
    for c in cases[2:]:
        assert c["queue_s"] >= WAIT_S - 0.1
        assert c["overhead_s"] < WAIT_S / 2  # a warm worker's second case: the wait is not in it
    assert all(c["overhead_s"] >= 0 and c["dispatch_s"] >= 0 for c in cases)


def test_records_keep_their_fields_and_older_records_are_reused(tmp_path, capsys):
    path = write_study(tmp_path, n_cases=2)
    study = load_study(path)
    store = run_study(study, results_dir=tmp_path / "r", progress=False)
    before = {"case_index", "case_hash", "parameters", "parameters_si", "study", "fstopt_version", "stage",
              "summary", "status", "wall_time_s"}  # an ok record's fields before cases were timed
    for rec in store.records():
        assert set(rec) == before | {"timing"}
        assert rec["case_hash"] in {c.hash for c in study.cases}
        # Records of earlier versions have no timing: strip it, as if written by one.
        del rec["timing"]
        store.write_record(rec)
    code = run_study(study, results_dir=tmp_path / "r", progress=False, cli=True)
    assert code == 0 and "0 computed, 2 reused, 0 failed" in capsys.readouterr().out
    assert len(store.table()) == 2


def _check_output(path, results):
    env = {**os.environ, "FSTOPT_RESULTS": str(results)}
    r = subprocess.run([sys.executable, "-m", "fstopt", "check", str(path)], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return next(line for line in r.stdout.splitlines() if "cases to run" in line)


def test_check_estimates_from_stored_compute_times(tmp_path):
    path = write_study(tmp_path, n_cases=5, name="est")
    data = yaml.safe_load(path.read_text())
    data["execution"]["workers"] = 2
    path.write_text(yaml.safe_dump(data))
    cases = load_study(path).cases
    store = ResultsStore(tmp_path / "results" / "est")
    for case, compute in zip(cases[:2], (60.0, 120.0)):
        store.write_record({"case_index": case.index, "case_hash": case.hash, "status": "ok", "stage": "irregularity",
                            "wall_time_s": 500.0, "timing": {"compute_s": compute}})
    # 3 cases on 2 workers: 2 rounds of the median 90 s compute time (the wall time is not used).
    line = _check_output(path, tmp_path / "results")
    assert "3 cases to run: about 3.0 min on 2 workers" in line
    assert "2 rounds of 90 s" in line and "median compute time of 2 stored cases" in line

    for case, wall in zip(cases[:2], (30.0, 50.0)):  # records written before cases were timed
        store.write_record({"case_index": case.index, "case_hash": case.hash, "status": "ok", "stage": "irregularity",
                            "wall_time_s": wall})
    line = _estimate(store, 3, 2)
    assert "about 1.3 min on 2 workers" in line and "median wall time of 2 stored cases" in line


def test_scaling_benchmark_runs_a_reduced_study(tmp_path):
    path = write_study(tmp_path, n_cases=3, name="tiny")
    out = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "sweep_scaling.py"), "--study", str(path),
                        "--workers", "1", "--limit", "2", "--json", str(out)],
                       cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "speed-up" in r.stdout and "cores" in r.stdout
    result = json.loads(out.read_text())
    (run,) = result["runs"]
    assert result["cases"] == 2 and run["workers"] == 1 and run["cases_ok"] == 2 and run["speedup"] == 1.0
    # The first two cases of the study, unchanged (same hashes).
    assert {c["case_hash"] for c in run["cases"]} == {c.hash for c in load_study(path).cases[:2]}
    assert run["compute_median_s"] > 0 and run["overhead_median_s"] >= 0
