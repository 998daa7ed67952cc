"""The assessment result: tables that carry their data, a summary, and figures."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd


def _plain(value):
    """JSON-friendly scalar: numpy scalars to Python, NaN to None."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


@dataclass
class AssessmentResult:
    """Levels of every receiver and band against the chosen limit.

    Attributes
    ----------
    config
        The :class:`fstopt.config.assessment.Assessment` used.
    levels
        (receiver, band) table: ``level_dB`` (weighted), ``limit_dB``,
        ``margin_dB`` (limit - level, positive passes), ``resolved`` and the band
        columns of :func:`fstopt.assess.band_levels`.
    overall
        One row per receiver: the assessed ``level_dB``, ``worst_band_Hz``,
        ``limit_dB``, ``margin_dB``, ``pass``, the weighted broadband level, the
        VDV and, where estimated, the secondary noise L_A,max.
    noise
        (receiver, band) secondary-noise table 16-200 Hz, or None.
    bands
        The band table.
    resolved_up_to_hz
        The site model's valid frequency [Hz], if given.
    info
        Method, references, limit lines, notes and the receivers left out
        (horizontal ones, for a standard of vertical vibration).
    vdv
        BS 6472-1 VDV of every receiver given (Wb vertical, Wd horizontal).
    """

    config: Any
    levels: pd.DataFrame
    overall: pd.DataFrame
    noise: pd.DataFrame | None
    bands: pd.DataFrame
    resolved_up_to_hz: float | None = None
    info: dict = field(default_factory=dict)
    vdv: pd.DataFrame | None = None

    # ------------------------------------------------------------------ summary
    def summary(self) -> dict[str, Any]:
        """Headline numbers, units in the keys; JSON-serialisable.

        The assessed level has a standard-specific key (``VLmax_dB`` for
        JGJ/T 170, ``VLzmax_dB`` for GB 10070, ``Lv_max_VdB`` or
        ``Lv_band_max_VdB`` for FTA); ``receivers`` holds the same per receiver.
        ``pass`` uses every band; where bands lie above ``resolved_up_to_Hz``
        their levels come from a model that does not carry those frequencies and
        ``pass_resolved_bands`` gives the verdict on the resolved ones only.
        """
        ov = self.overall
        worst = ov["margin_dB"].idxmin()
        key = self.info["level_key"]
        unresolved = self.levels.loc[~self.levels["resolved"], "nominal_Hz"].unique().tolist()
        out: dict[str, Any] = {
            "assessment_standard": self.config.standard,
            "assessment_zone": self.config.zone,
            "assessment_period": self.config.period,
            "assessment_level_reference": self.info["level_reference"],
            key: _plain(float(ov["level_dB"].max())),
            "limit_dB": _plain(float(ov.loc[worst, "limit_dB"])),
            "margin_dB": _plain(float(ov.loc[worst, "margin_dB"])),
            "pass": bool((ov["margin_dB"] >= 0).all()),
            "worst_receiver": _plain(worst),
            "worst_band_Hz": _plain(float(ov.loc[worst, "worst_band_Hz"])),
            "resolved_up_to_Hz": _plain(self.resolved_up_to_hz),
            "all_bands_resolved": not unresolved,
            "unresolved_bands_Hz": [float(b) for b in unresolved],
            "margin_resolved_bands_dB": _plain(float(ov["margin_resolved_dB"].min())),
            # No verdict when nothing assessed is resolved.
            "pass_resolved_bands": (bool((ov["margin_resolved_dB"].dropna() >= 0).all())
                                    if ov["margin_resolved_dB"].notna().any() else None),
            "VDV_max_m_s1.75": _plain(float((self.vdv if self.vdv is not None else ov)["VDV_m_s1.75"].max())),
            "excluded_receivers": list(self.info.get("excluded_receivers", [])),
            "band_method": self.info["band_method"],
            "running_rms": self.info["running_rms"],
            "running_rms_window_s": self.info["running_rms_window_s"],
            "lowest_band_bins": _plain(self.info["lowest_band_bins"]),
        }
        if self.config.standard == "fta":
            out["assessment_events"] = self.config.events
        if "noise_LAmax_dBA" in ov and ov["noise_LAmax_dBA"].notna().any():
            k = ov["noise_margin_dB"].idxmin() if ov["noise_margin_dB"].notna().any() else ov["noise_LAmax_dBA"].idxmax()
            out["secondary_noise_LAmax_dBA"] = _plain(float(ov["noise_LAmax_dBA"].max()))
            out["secondary_noise_limit_dBA"] = _plain(float(ov.loc[k, "noise_limit_dBA"]))
            out["secondary_noise_margin_dB"] = _plain(float(ov["noise_margin_dB"].min()))
            out["secondary_noise_method"] = self.noise.attrs.get("method") if self.noise is not None else None
        receivers = {}
        for name, row in ov.iterrows():
            entry = {
                key: _plain(float(row["level_dB"])),
                "worst_band_Hz": _plain(float(row["worst_band_Hz"])),
                "margin_dB": _plain(float(row["margin_dB"])),
                "pass": bool(row["pass"]),
                "VDV_m_s1.75": _plain(float(row["VDV_m_s1.75"])),
            }
            if "floor" in row:
                entry["floor"] = _plain(row["floor"])
            if "noise_LAmax_dBA" in row:
                entry["secondary_noise_LAmax_dBA"] = _plain(float(row["noise_LAmax_dBA"]))
            receivers[str(name)] = entry
        out["receivers"] = receivers
        return out

    # ------------------------------------------------------------------ views
    def by_floor(self) -> pd.DataFrame:
        """(floor, band) table of the worst receiver of each floor: highest level, lowest margin.

        Without a ``floor`` coordinate every receiver is its own row.
        """
        lv = self.levels.reset_index()
        key = "floor" if "floor" in lv else "receiver"
        grouped = lv.groupby([key, "band"], sort=True)
        out = grouped.agg(
            level_dB=("level_dB", "max"), limit_dB=("limit_dB", "min"), margin_dB=("margin_dB", "min"),
            resolved=("resolved", "all"), nominal_Hz=("nominal_Hz", "first"),
        )
        return out

    def floor_summary(self) -> pd.DataFrame:
        """One row per floor (or receiver, without floors): the receiver with the least margin there,
        its level, worst band, limit, margin and verdict, and the margin over the resolved bands only."""
        ov = self.overall.copy()
        ov.index.name = "receiver"
        ov = ov.reset_index()
        key = "floor" if "floor" in ov else "receiver"
        worst = ov.loc[ov.groupby(key, sort=True)["margin_dB"].idxmin()]
        cols = [c for c in ("receiver", "level_dB", "worst_band_Hz", "limit_dB", "margin_dB", "pass",
                            "margin_resolved_dB") if c in worst and c != key]
        return worst.set_index(key)[cols]

    # ------------------------------------------------------------------ figures
    def plot_levels(self, ax=None, *, receivers=None, by_floor: bool | None = None):
        """One-third-octave spectra with the limit lines (the seed's Fig. 8). Returns the figure."""
        from ..plots.levels import plot_levels

        return plot_levels(self, ax=ax, receivers=receivers, by_floor=by_floor)

    def plot_exceedance(self, ax=None):
        """Floors (or receivers) × bands heat map of the margin [dB]. Returns the figure."""
        from ..plots.levels import plot_exceedance

        return plot_exceedance(self, ax=ax)

    # ------------------------------------------------------------------ files
    def save(self, out_dir: str | Path) -> None:
        """Write levels.csv, overall.csv, noise.csv and the two figures into ``out_dir``."""
        from ..io import atomic_write_text

        out_dir = Path(out_dir)
        atomic_write_text(out_dir / "levels.csv", self.levels.to_csv())
        atomic_write_text(out_dir / "overall.csv", self.overall.to_csv())
        if self.noise is not None:
            atomic_write_text(out_dir / "noise.csv", self.noise.to_csv())
        import matplotlib.pyplot as plt

        for name, fig in (("levels.png", self.plot_levels()), ("exceedance.png", self.plot_exceedance())):
            tmp = out_dir / f".{name}.tmp.png"
            fig.savefig(tmp, dpi=150)
            tmp.replace(out_dir / name)
            plt.close(fig)
