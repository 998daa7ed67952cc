"""The results store: one record per case, written atomically, keyed by the case hash.

Layout under the store root (default ``results/<study name>``):

    cases/<hash>.json            the record: parameters, status, summary metrics, error, timing
    cases/<hash>.bands.parquet   band levels (receiver × band), when the study keeps them
    sweep_timing.json            the per-case timing of the last sweep that computed cases

The JSON record is written last, so a case counts as done only when all its files
are whole. A killed sweep leaves whole records and, at worst, an orphan table that
the next run overwrites.

A record's ``timing`` (seconds; absent from records of earlier versions) holds
the parts of the case's time known when the record is written: ``compute_s``
(the simulate call), ``queue_s`` (waiting for a free worker) and the overhead
parts ``prepare_s``, ``dispatch_s``, ``setup_s``, ``finish_s``. A record cannot
hold the time of its own writing, nor of its return to the runner: those two
(``commit_s``, ``return_s``) and the total ``overhead_s`` are in
``sweep_timing.json`` (see :mod:`fstopt.study.runner` for the definitions).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pandas as pd

from ..io import atomic_write_json


def default_root(study_name: str, results_dir: str | Path | None = None) -> Path:
    base = Path(results_dir) if results_dir is not None else Path(os.environ.get("FSTOPT_RESULTS", "results"))
    return base / study_name


class ResultsStore:
    """Whole case records under ``root``."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self.cases_dir = self.root / "cases"

    def record_path(self, case_hash: str) -> Path:
        return self.cases_dir / f"{case_hash}.json"

    def bands_path(self, case_hash: str) -> Path:
        return self.cases_dir / f"{case_hash}.bands.parquet"

    def has(self, case_hash: str, *, ok_only: bool = True, stage: str | None = None) -> bool:
        """A record of the case is stored (and succeeded, with ``ok_only``), run at least to ``stage``.

        A record of an earlier stage does not stand in for a later one: a study first run to the
        track stage and then to the levels must compute them.
        """
        path = self.record_path(case_hash)
        if not path.is_file():
            return False
        record = self.read(case_hash)
        if ok_only and record.get("status") != "ok":
            return False
        if stage is not None:
            from ..pipeline import STAGES

            done = record.get("stage")
            if done not in STAGES or STAGES.index(done) < STAGES.index(stage):
                return False
        return True

    def read(self, case_hash: str) -> dict[str, Any]:
        return json.loads(self.record_path(case_hash).read_text(encoding="utf-8"))

    def write(self, record: dict[str, Any], bands: pd.DataFrame | None = None) -> None:
        """Store a case: the band table first, the record (the commit mark) last."""
        if bands is not None:
            self.write_bands(record["case_hash"], bands)
        self.write_record(record)

    def write_bands(self, case_hash: str, bands: pd.DataFrame) -> None:
        """A case's band table; the case is not done until its record is written after it."""
        self.cases_dir.mkdir(parents=True, exist_ok=True)
        tmp = self.bands_path(case_hash).with_suffix(".parquet.tmp")
        bands.to_parquet(tmp)
        os.replace(tmp, self.bands_path(case_hash))

    def write_record(self, record: dict[str, Any]) -> None:
        """A case's record, atomically: the mark that the case is done."""
        atomic_write_json(self.record_path(record["case_hash"]), record)

    @property
    def sweep_timing_path(self) -> Path:
        return self.root / "sweep_timing.json"

    def write_sweep_timing(self, timing: dict[str, Any]) -> None:
        atomic_write_json(self.sweep_timing_path, timing)

    def sweep_timing(self) -> dict[str, Any] | None:
        """The timing of the last sweep that computed cases here, if any."""
        path = self.sweep_timing_path
        return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None

    def records(self) -> list[dict[str, Any]]:
        if not self.cases_dir.is_dir():
            return []
        out = []
        for path in sorted(self.cases_dir.glob("*.json")):
            out.append(json.loads(path.read_text(encoding="utf-8")))
        return out

    def table(self) -> pd.DataFrame:
        """One row per case: index, hash, status, parameters (as given and in SI), metrics."""
        rows = []
        for rec in self.records():
            row = {"case": rec["case_index"], "case_hash": rec["case_hash"], "status": rec["status"]}
            row.update({f"param:{k}": v for k, v in rec.get("parameters", {}).items()})
            row.update({f"{k}": v for k, v in rec.get("parameters_si", {}).items()})
            for key, value in rec.get("summary", {}).items():
                if isinstance(value, (int, float, str, bool)) or value is None:
                    row[key] = value
            row["error"] = rec.get("error")
            rows.append(row)
        if not rows:
            return pd.DataFrame(columns=["case", "case_hash", "status"])
        return pd.DataFrame(rows).sort_values("case").set_index("case")

    def bands(self) -> pd.DataFrame:
        """Long table of band levels of every stored case that kept them."""
        frames = []
        for rec in self.records():
            path = self.bands_path(rec["case_hash"])
            if rec.get("status") == "ok" and path.is_file():
                df = pd.read_parquet(path).reset_index()
                df.insert(0, "case", rec["case_index"])
                frames.append(df)
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def load_results(study, results_dir: str | Path | None = None) -> pd.DataFrame:
    """One row per case of a study (a path to a study file or a loaded study)."""
    from .definition import load_study

    if not hasattr(study, "cases"):
        study = load_study(study)
    return ResultsStore(default_root(study.name, results_dir)).table()
