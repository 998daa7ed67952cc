"""`fstopt simulate` with a comparison case: both runs, the seed's Fig. 9, the verdicts; a bad comparison refused."""

import json
import os
import subprocess
import sys

import yaml

from conftest import ROOT
from test_site_common import tiny_site


def scenario_file(tmp_path, compare):
    data = {
        "name": "small",
        "seed": 1,
        "train": {"cars": [{"preset": "a_type_motor"}], "speed": "60 km/h", "model": "vertical"},
        "track": {"preset": "seed_fst"},
        "irregularity": {"preset": "seed_us6_sato"},
        "solver": {"time_step": "1e-4 s", "record_length": "25 m"},
        "site": tiny_site().model_dump(mode="json"),
        "compare": compare,
    }
    path = tmp_path / "small.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def run(path, out, tmp_path):
    env = {**os.environ, "FSTOPT_CACHE": str(tmp_path / "cache")}
    return subprocess.run([sys.executable, "-m", "fstopt", "simulate", str(path), "--out", str(out), "--no-progress"],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=900)


def test_simulate_runs_the_comparison_case_and_draws_both(tmp_path):
    out = tmp_path / "out"
    r = run(scenario_file(tmp_path, {"train.speed": "90 km/h"}), out, tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    base = json.loads((out / "summary.json").read_text())
    other = json.loads((out / "compare" / "summary.json").read_text())
    assert abs(base["train_speed_m_s"] - 60 / 3.6) < 1e-9 and abs(other["train_speed_m_s"] - 90 / 3.6) < 1e-9
    assert (out / "comparison.png").stat().st_size > 10_000
    assert r.stdout.count("per floor (worst receiver)") == 2  # the verdict of each case
    assert "comparison case 90 km/h" in r.stdout


def test_a_bad_comparison_is_refused_before_any_work(tmp_path):
    out = tmp_path / "out"
    r = run(scenario_file(tmp_path, {"train.sped": "90 km/h"}), out, tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "compare" in r.stderr and "did you mean 'speed'" in r.stderr
    assert not out.exists() and not (tmp_path / "cache").exists()
