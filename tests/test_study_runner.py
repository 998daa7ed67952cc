"""Sweeps: identical results on any worker count and backend, nothing lost on a kill, failures recorded."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
import yaml

from fstopt.study.definition import load_study
from fstopt.study.runner import run_study

from conftest import ROOT, STUDIES

pytest.importorskip("fstopt.irregularity", reason="needs the irregularity stage")


def write_study(tmp_path, n_cases=4, name="s", extra_params=None, track_length="400 m"):
    base = yaml.safe_load((STUDIES / "paper_hotel.yaml").read_text())
    base["solver"]["track_length"] = track_length
    params = {"train.speed": {"range": ["40 km/h", "140 km/h"], "count": n_cases}}
    params.update(extra_params or {})
    study = {"name": name, "base": base, "parameters": params, "sampler": {"kind": "factorial", "seed": 5},
             "execution": {"workers": 1, "stage": "irregularity"}}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(study))
    return path


def metrics(store):
    table = store.table()
    cols = [c for c in table.columns if c.startswith("irregularity_rms")]
    assert cols, "the irregularity stage reports its rms values"
    return table[["case_hash", *cols]].sort_values("case_hash").reset_index(drop=True)


def test_one_two_workers_and_dask_agree(tmp_path):
    study = load_study(write_study(tmp_path))
    one = run_study(study, workers=1, results_dir=tmp_path / "w1", progress=False)
    two = run_study(study, workers=2, results_dir=tmp_path / "w2", progress=False)
    pytest.importorskip("dask.distributed")
    dask = run_study(study, workers=2, backend="dask", results_dir=tmp_path / "dask", progress=False)
    a, b, c = metrics(one), metrics(two), metrics(dask)
    assert len(a) == 4 and (a["irregularity_rms_vertical_left_m"] > 0).all()
    assert a.equals(b) and a.equals(c)


def test_rerun_reuses_every_case(tmp_path, capsys):
    path = write_study(tmp_path, n_cases=3)
    study = load_study(path)
    run_study(study, results_dir=tmp_path / "r", progress=False, cli=True)
    code = run_study(study, results_dir=tmp_path / "r", progress=False, cli=True)
    assert code == 0
    assert "0 computed, 3 reused, 0 failed" in capsys.readouterr().out


def test_killed_sweep_leaves_whole_records_and_resumes(tmp_path):
    path = write_study(tmp_path, n_cases=12, name="kill", track_length="20 km")
    env = {**os.environ, "FSTOPT_RESULTS": str(tmp_path / "results")}
    cases_dir = tmp_path / "results" / "kill" / "cases"
    proc = subprocess.Popen([sys.executable, "-m", "fstopt", "sweep", str(path), "--workers", "1"],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and len(list(cases_dir.glob("*.json"))) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    partial = list(cases_dir.glob("*.json"))
    assert 3 <= len(partial) < 12, "the kill came mid-sweep"
    for p in partial:
        json.loads(p.read_text())  # every record that exists is whole
    r = subprocess.run([sys.executable, "-m", "fstopt", "sweep", str(path), "--workers", "1"],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"{len(partial)} reused" in r.stdout
    records = list(cases_dir.glob("*.json"))
    assert len(records) == 12 and not list(cases_dir.glob("*.tmp"))
    resumed = load_study(path)
    fresh = run_study(resumed, results_dir=tmp_path / "fresh", progress=False)
    from fstopt.study.store import ResultsStore

    assert metrics(ResultsStore(tmp_path / "results" / "kill")).equals(metrics(fresh))


def test_failing_case_is_recorded_and_the_others_finish(tmp_path):
    # 1000 km at 0.01 m needs 1e8 points, beyond what a sample may hold: refused when it runs.
    path = write_study(tmp_path, n_cases=2, name="fails",
                       extra_params={"solver.track_length": {"values": ["400 m", "1000 km"]}})
    env = {**os.environ, "FSTOPT_RESULTS": str(tmp_path / "results")}
    r = subprocess.run([sys.executable, "-m", "fstopt", "sweep", str(path), "--workers", "2"],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 4, r.stderr
    assert "2 computed, 0 reused, 2 failed" in r.stdout  # 2 speeds × 2 lengths
    from fstopt.study.store import ResultsStore

    table = ResultsStore(tmp_path / "results" / "fails").table()
    assert len(table) == 4
    failed = table[table["status"] == "failed"]
    assert len(failed) == 2 and (failed["param:solver.track_length"] == "1000 km").all()
    assert failed["error"].str.contains("points").all()
    assert (table[table["status"] == "ok"]["irregularity_rms_vertical_left_m"] > 0).all()


def test_results_command_writes_table_and_figures(tmp_path):
    path = write_study(tmp_path, n_cases=3, name="table")
    env = {**os.environ, "FSTOPT_RESULTS": str(tmp_path / "results")}
    empty = subprocess.run([sys.executable, "-m", "fstopt", "results", str(path)], cwd=ROOT, env=env,
                           capture_output=True, text=True, timeout=120)
    assert empty.returncode == 2 and "run 'fstopt sweep' first" in empty.stderr
    run_study(load_study(path), results_dir=tmp_path / "results", progress=False)
    figs, csv = tmp_path / "figs", tmp_path / "t.csv"
    r = subprocess.run([sys.executable, "-m", "fstopt", "results", str(path), "--plots", str(figs), "--csv", str(csv),
                        "--metric", "irregularity_rms_vertical_left_m"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (figs / "metric_vs_parameters.png").stat().st_size > 0
    import pandas as pd

    table = pd.read_csv(csv)
    assert sorted(table["train.speed"].round(4)) == sorted(round(v / 3.6, 4) for v in (40, 90, 140))


def quick_simulate(scenario, stages, progress):
    """A stand-in case: nothing computed, so only the store's bookkeeping is tested."""
    from types import SimpleNamespace

    return SimpleNamespace(summary=lambda: {"train_speed_m_s": scenario.train.speed}, levels=None)


def test_records_of_an_earlier_stage_are_not_reused_for_a_later_one(tmp_path, capsys):
    path = write_study(tmp_path, n_cases=2)
    study = load_study(path)
    root = tmp_path / "r"
    run_study(study, results_dir=root, progress=False, cli=True, simulate=quick_simulate)  # irregularity
    capsys.readouterr()
    data = yaml.safe_load(path.read_text())
    data["execution"]["stage"] = "track"
    path.write_text(yaml.safe_dump(data))
    later = load_study(path)
    assert [c.hash for c in later.cases] == [c.hash for c in study.cases]  # the stage is not in the hash
    run_study(later, results_dir=root, progress=False, cli=True, simulate=quick_simulate)
    assert "2 computed, 0 reused" in capsys.readouterr().out
    # and a record of a later stage serves an earlier one
    run_study(study, results_dir=root, progress=False, cli=True, simulate=quick_simulate)
    assert "0 computed, 2 reused" in capsys.readouterr().out


def test_every_distinct_site_is_built_once_before_the_cases(tmp_path, monkeypatch):
    import fstopt.site as site_pkg
    from fstopt.study.runner import _prepare_site

    built = []
    monkeypatch.setattr(site_pkg, "build_site", lambda site, track, progress=True: built.append(track.slab.length))
    path = write_study(tmp_path, n_cases=2, extra_params={"track.slab.length": {"values": ["25 m", "20 m"]}})
    study = load_study(path)
    assert len(study.cases) == 4  # 2 speeds × 2 slab lengths
    _prepare_site(study.cases, "levels")
    assert sorted(built) == [20.0, 25.0]  # one site per slab layout, not per case
    built.clear()
    _prepare_site(study.cases, "track")  # no site stage: nothing built
    assert built == []
