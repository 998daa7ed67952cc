"""The command line: help, check, presets, and bad input (exit 2, no traceback, nothing written)."""

import subprocess
import sys

import pytest

from conftest import ROOT, STUDIES


def fstopt(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "fstopt", *args], capture_output=True, text=True, cwd=cwd, timeout=120)


@pytest.mark.parametrize("command", ["simulate", "sweep", "results", "fit", "optimise", "check", "presets"])
def test_every_command_has_help(command):
    r = fstopt(command, "--help")
    assert r.returncode == 0 and "usage: fstopt " + command in r.stdout


@pytest.mark.parametrize("path", sorted(STUDIES.glob("*.yaml")), ids=lambda p: p.name)
def test_check_accepts_shipped_files(path):
    r = fstopt("check", str(path))
    assert r.returncode == 0, r.stderr
    assert "m/s" in r.stdout  # resolved values carry their units


def test_check_prints_resolved_si_values():
    r = fstopt("check", str(STUDIES / "paper_hotel.yaml"), "--set", "train.speed=140 km/h")
    line = next(l for l in r.stdout.splitlines() if l.startswith("train.speed"))
    assert line.split()[1:] == ["38.8889", "m/s"]


def test_presets_lists_sources():
    r = fstopt("presets")
    assert r.returncode == 0
    assert "a_type_motor" in r.stdout and "seed_table3" in r.stdout and "2150" in r.stdout


def test_bad_input_exits_2_without_traceback_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((STUDIES / "paper_hotel.yaml").read_text().replace("speed: 80 km/h", "speed: 80 MN/m"))
    out = tmp_path / "out"
    r = fstopt("simulate", str(bad), "--out", str(out))
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "bad.yaml" in r.stderr and "train.speed" in r.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [bad]


def test_bad_study_exits_2(tmp_path):
    bad = tmp_path / "study.yaml"
    bad.write_text(f"base: {STUDIES / 'paper_hotel.yaml'}\nparameters:\n  track.fastener.stifness:\n    values: [1e7]\n")
    r = fstopt("sweep", str(bad))
    assert r.returncode == 2 and "did you mean 'stiffness'" in r.stderr and "Traceback" not in r.stderr


def test_missing_file_exits_2(tmp_path):
    r = fstopt("check", str(tmp_path / "nope.yaml"))
    assert r.returncode == 2 and "file not found" in r.stderr


def test_check_says_which_site_models_are_cached(tmp_path):
    import os
    import re

    env = {**os.environ, "FSTOPT_CACHE": str(tmp_path / "cache"), "FSTOPT_RESULTS": str(tmp_path / "results")}

    def site_line():
        r = subprocess.run([sys.executable, "-m", "fstopt", "check", str(STUDIES / "speed.yaml")], capture_output=True,
                           text=True, cwd=ROOT, env=env, timeout=120)
        assert r.returncode == 0, r.stderr
        return next(line for line in r.stdout.splitlines() if line.startswith("site models:"))

    line = site_line()
    assert "1 needed, 0 in the cache" in line  # six speeds, one site layout
    (key,) = re.findall(r"to build before the cases: ([0-9a-f]{16})", line)
    (tmp_path / "cache").mkdir()
    (tmp_path / "cache" / f"site-{key}.npz").write_bytes(b"")
    assert "1 needed, 1 in the cache" in site_line()
