"""The whole chain for one scenario: irregularity → track → site → floors → levels.

Each stage is a plain function of the previous stages' outputs; nothing reaches
back. ``simulate(scenario, stages=...)`` stops after the last stage asked for.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from . import __version__
from .config.scenario import Scenario
from .errors import NotBuiltError
from .io import atomic_directory, atomic_write_json, atomic_write_text

STAGES = ("irregularity", "track", "site", "receivers", "levels")


@dataclass
class SimulationResult:
    """Every stage's output of one scenario; figures and tables are made from it."""

    scenario: Scenario
    stages: tuple[str, ...]
    irregularity: Any = None
    track: Any = None
    site: Any = None
    transfer: Any = None
    receivers: Any = None
    assessment: Any = None
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def levels(self):
        """Receiver × band levels with limit and margin (pandas DataFrame), if assessed."""
        return None if self.assessment is None else self.assessment.levels

    def summary(self) -> dict[str, Any]:
        """Headline metrics, units in the keys, with the version and the case hash."""
        out: dict[str, Any] = {
            "fstopt_version": __version__,
            "case_hash": self.scenario.case_hash(),
            "scenario_name": self.scenario.name,
            "stages": list(self.stages),
            "train_speed_m_s": self.scenario.train.speed,
        }
        if self.irregularity is not None:
            out.update(_irregularity_summary(self.irregularity))
        if self.track is not None:
            out.update(self.track.summary())
        if self.site is not None and hasattr(self.site, "valid_up_to_hz"):
            out["site_valid_up_to_Hz"] = float(self.site.valid_up_to_hz)
        if self.assessment is not None:
            out.update(self.assessment.summary())
        out.update({f"time_{k}_s": v for k, v in self.timings_s.items()})
        return out

    def save(self, out_dir: str | Path) -> Path:
        """Write tables, figures and summary.json into ``out_dir``, atomically."""
        out_dir = Path(out_dir)
        with atomic_directory(out_dir) as tmp:
            self.write_into(tmp)
        return out_dir

    def write_into(self, folder: Path) -> None:
        """Write the files of :meth:`save` into an existing folder (the caller makes it atomic)."""
        atomic_write_text(folder / "scenario.yaml", yaml.safe_dump(self.scenario.model_dump(mode="json"), sort_keys=False))
        for stage_obj in (self.irregularity, self.track, self.assessment):
            if stage_obj is not None and hasattr(stage_obj, "save"):
                stage_obj.save(folder)
        atomic_write_json(folder / "summary.json", self.summary())


def _irregularity_summary(sample) -> dict[str, float]:
    """RMS of each rail's vertical and lateral irregularity [m]."""
    import numpy as np

    ds = sample.dataset
    out = {}
    for var in ("vertical", "lateral"):
        for rail in ds["rail"].values:
            values = ds[var].sel(rail=rail).values
            out[f"irregularity_rms_{var}_{rail}_m"] = float(np.sqrt(np.mean(values**2)))
    return out


def _need(module: str, name: str, stage: str):
    """The function a stage runs, or a clear NotBuiltError if that stage is not available."""
    import importlib

    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        raise NotBuiltError(f"the {stage!r} stage is not built yet ({module}.{name} is missing)") from None


def simulate(scenario: Scenario, stages: tuple[str, ...] | str | None = None, *, progress: bool = True) -> SimulationResult:
    """Run the scenario through the pipeline.

    Parameters
    ----------
    scenario
        A validated scenario (:func:`fstopt.load_scenario`).
    stages
        The stages to run, in pipeline order; a single name means "up to and
        including this stage". Default: all.
    progress
        Show progress bars on long stages.
    """
    if stages is None:
        stages = STAGES
    elif isinstance(stages, str):
        stages = (stages,)
    unknown = [s for s in stages if s not in STAGES]
    if unknown:
        from .config.errors import InputError

        raise InputError(f"unknown stage {unknown[0]!r}; stages are {', '.join(STAGES)}")
    last = max(STAGES.index(s) for s in stages)
    run = STAGES[: last + 1]
    result = SimulationResult(scenario=scenario, stages=run)

    def timed(name, fn, *args, **kwargs):
        t0 = time.perf_counter()
        value = fn(*args, **kwargs)
        result.timings_s[name] = time.perf_counter() - t0
        return value

    generate = _need("fstopt.irregularity", "generate", "irregularity")
    length = _track_length_for_irregularity(scenario)
    result.irregularity = timed("irregularity", generate, scenario.irregularity, length, scenario.seed)
    if "track" not in run:
        return result

    simulate_track = _need("fstopt.dynamics", "simulate_track", "track")
    result.irregularity = _lead_in(scenario, result.irregularity)
    result.track = timed("track", simulate_track, scenario, result.irregularity, progress=progress)
    if "site" not in run:
        return result

    if scenario.site is None:
        from .config.errors import InputError

        raise InputError("the 'site' stage needs a 'site' section in the scenario")
    build_site = _need("fstopt.site", "build_site", "site")
    result.site = timed("site", build_site, scenario.site, scenario.track, progress=progress)
    if "receivers" not in run:
        return result

    responses = _need("fstopt.response", "receiver_accelerations", "receivers")
    result.transfer, result.receivers = timed("receivers", responses, result.site, result.track)
    if "levels" not in run:
        return result

    assess = _need("fstopt.assess", "assess", "levels")
    valid = getattr(result.site, "valid_up_to_hz", None)
    result.assessment = timed("levels", assess, result.receivers, scenario.assessment, resolved_up_to_hz=valid)
    return result


# The irregularity fades in over this length ahead of the leading wheel's start.
LEAD_IN_M = 20.0


def _lead_in(scenario: Scenario, sample):
    """The sample faded in ahead of the train's starting position.

    The run starts from static equilibrium; on a rough track the nonlinear
    wheel/rail statics of 32 wheelsets may have no clean solution (a wheel on a
    local dip or flange). Starting on smooth rails and fading the roughness in
    before the recorded zone gives every recorded support the full irregularity
    and a start that always exists.
    """
    if not sample.dataset["vertical"].any() and not sample.dataset["lateral"].any():
        return sample
    plan = _run_plan(scenario)
    start = plan.train_start_m + 0.5
    end = min(start + LEAD_IN_M, plan.record_start_m - 0.5)
    if end <= start:
        return sample
    return sample.tapered(start, end)


def _track_length_for_irregularity(scenario: Scenario) -> float:
    """Length of irregularity to draw: the whole modelled track of the dynamics stage.

    The same length whether or not the track stage runs, so that a case's
    irregularity is the same sample in every run of it.
    """
    if scenario.solver.track_length is not None:
        return float(scenario.solver.track_length)
    return float(_run_plan(scenario).track_length_m)


_PLANS: dict[str, Any] = {}


def _run_plan(scenario: Scenario):
    """The dynamics stage's run plan (lengths, start, recorded zone), computed once per case."""
    from .dynamics.plan import plan_run
    from .vehicle.system import build_vehicle

    key = scenario.case_hash()
    if key not in _PLANS:
        if len(_PLANS) > 8:
            _PLANS.clear()
        _PLANS[key] = plan_run(scenario, build_vehicle(scenario.train, n_wheels=scenario.track.rail_count))
    return _PLANS[key]
