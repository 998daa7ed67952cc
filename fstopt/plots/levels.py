"""Figures of vibration levels, made from assessment results (never by re-running a model)."""

from __future__ import annotations

import os
import sys

import numpy as np


def _pyplot():
    """matplotlib.pyplot, on the Agg backend unless the caller already chose one."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("MPLBACKEND"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _band_labels(nominal_hz) -> list[str]:
    return [f"{f:g}" for f in nominal_hz]


def _series(result, receivers=None, by_floor=None):
    """(label, levels table) per line: floors' worst receivers or the receivers themselves."""
    lv = result.levels
    has_floor = "floor" in lv.columns
    if by_floor is None:
        by_floor = has_floor and receivers is None
    if by_floor and has_floor:
        table = result.by_floor()
        return [(f"F{floor}", table.xs(floor, level="floor")) for floor in table.index.get_level_values(0).unique()]
    names = lv.index.get_level_values("receiver").unique()
    if receivers is not None:
        names = [n for n in names if n in set(receivers)]
    return [(str(n), lv.xs(n, level="receiver")) for n in names]


def _shade_unresolved(ax, resolved: np.ndarray) -> None:
    idx = np.flatnonzero(~np.asarray(resolved, dtype=bool))
    if idx.size:
        ax.axvspan(idx[0] - 0.5, len(resolved) - 0.5, color="0.85", zorder=0,
                   label="above the site model's valid frequency")


def _draw_limits(ax, result, x) -> None:
    band_limits = result.levels["limit_dB"].groupby(level="band", sort=False).first().to_numpy()
    if np.all(np.isfinite(band_limits)) and np.ptp(band_limits) == 0:
        styles = [("r", ":"), ("m", ":"), ("k", "--")]
        for (label, value), (colour, ls) in zip(result.info["limit_lines_dB"].items(), styles):
            ax.axhline(value, color=colour, ls=ls, lw=1.5, label=label)
    else:
        ax.step(x, band_limits, where="mid", color="r", ls=":", lw=1.5, label="limit")


def _set_level_limits(ax, levels, limit_values) -> None:
    """Room above the highest level or limit; at most 70 dB below it (empty bands read -200 dB)."""
    values = np.concatenate([np.ravel(v) for v in levels] + [np.ravel(limit_values)])
    values = values[np.isfinite(values)]
    if values.size:
        top = float(values.max()) + 5.0
        ax.set_ylim(max(float(values.min()) - 2.0, top - 70.0), top)


def _ylabel(result) -> str:
    if result.info.get("quantity") == "velocity":
        return "velocity level (VdB re 1 µin/s)"
    return f"weighted level VL (dB re 1e-6 m/s²), {result.info.get('weighting', '')}"


def plot_levels(result, ax=None, *, receivers=None, by_floor=None):
    """One-third-octave band levels with the limit lines (the seed paper's Fig. 8).

    Parameters
    ----------
    result
        An :class:`fstopt.assess.AssessmentResult`.
    ax
        Axes to draw on; a new figure when None.
    receivers
        Receiver names to draw (default: every floor's worst receiver when
        floors are known, else every receiver).
    by_floor
        Force (True) or refuse (False) the per-floor view.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fig, ax = (plt.subplots(figsize=(8, 4.8)) if ax is None else (ax.figure, ax))
    series = _series(result, receivers, by_floor)
    nominal = result.bands["nominal_Hz"].to_numpy()
    x = np.arange(len(nominal))
    _shade_unresolved(ax, result.levels.groupby(level="band", sort=False)["resolved"].all().to_numpy())
    for label, table in series:
        ax.plot(x, table["level_dB"].to_numpy(), marker="o", ms=3.5, lw=1.2, label=label)
    _draw_limits(ax, result, x)
    _set_level_limits(ax, [t["level_dB"].to_numpy() for _, t in series],
                      list(result.info["limit_lines_dB"].values()) + list(result.levels["limit_dB"]))
    ax.set_xticks(x, _band_labels(nominal), rotation=60)
    ax.set_xlabel("centre frequency of one-third octave (Hz)")
    ax.set_ylabel(_ylabel(result))
    ax.set_title(f"{result.info['standard_title']}: zone {result.config.zone}, {result.config.period}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2 if len(series) > 6 else 1, loc="best")
    fig.tight_layout()
    return fig


def plot_exceedance(result, ax=None):
    """Floors (or receivers) × bands map of the margin [dB]; red exceeds the limit.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    table = result.by_floor()
    key = table.index.names[0]
    rows = table.index.get_level_values(0).unique()
    margin = np.vstack([table.xs(r, level=key)["margin_dB"].to_numpy() for r in rows])
    nominal = result.bands["nominal_Hz"].to_numpy()
    fig, ax = (plt.subplots(figsize=(9, 1.2 + 0.45 * len(rows))) if ax is None else (ax.figure, ax))
    finite = margin[np.isfinite(margin)]
    # Colours saturate at ±30 dB: an empty band's huge margin must not wash out the ones near the limit.
    span = float(np.clip(np.max(np.abs(finite)), 5.0, 30.0)) if finite.size else 5.0
    image = ax.imshow(margin, cmap="RdBu", vmin=-span, vmax=span, aspect="auto", origin="lower")
    if margin.size <= 400:
        for (i, j), value in np.ndenumerate(margin):
            if np.isfinite(value):
                ax.text(j, i, f"{value:.0f}", ha="center", va="center", fontsize=6,
                        color="white" if abs(value) > 0.6 * span else "black")
    resolved = table.xs(rows[0], level=key)["resolved"].to_numpy()
    for j in np.flatnonzero(~resolved):
        ax.add_patch(plt.Rectangle((j - 0.5, -0.5), 1, len(rows), fill=False, hatch="//", lw=0, color="0.4"))
    ax.set_xticks(np.arange(len(nominal)), _band_labels(nominal), rotation=60)
    ax.set_yticks(np.arange(len(rows)), [f"F{r}" if key == "floor" else str(r) for r in rows])
    ax.set_xlabel("centre frequency of one-third octave (Hz)")
    ax.set_ylabel("floor" if key == "floor" else "receiver")
    ax.set_title("margin to the limit (dB): negative exceeds; hatched: not resolved by the site model")
    fig.colorbar(image, ax=ax, label="limit - level (dB)")
    fig.tight_layout()
    return fig


def plot_comparison(a, b, labels=("case a", "case b"), *, receivers=None, by_floor=None):
    """Spectra of two assessments side by side, per floor or receiver (the seed paper's Fig. 9).

    Parameters
    ----------
    a, b
        Two :class:`fstopt.assess.AssessmentResult` of the same receivers.
    labels
        Names of the two cases (e.g. ``("80 km/h", "140 km/h")``).
    receivers, by_floor
        As for :func:`plot_levels`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..config.errors import InputError

    plt = _pyplot()
    if len(labels) != 2:
        raise InputError(f"labels: give two case names, got {labels!r}")
    series_a = dict(_series(a, receivers, by_floor))
    series_b = dict(_series(b, receivers, by_floor))
    common = [k for k in series_a if k in series_b]
    if not common:
        raise InputError("plot_comparison: the two results have no receiver or floor in common")
    bands = [f for f in a.bands.index if f in set(b.bands.index)]
    n = len(common)
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.4 * rows), squeeze=False, sharey=True)
    x = np.arange(len(bands))
    for ax, key in zip(axes.ravel(), common):
        ax.plot(x, series_a[key].loc[bands, "level_dB"].to_numpy(), "-o", ms=3, label=labels[0])
        ax.plot(x, series_b[key].loc[bands, "level_dB"].to_numpy(), "--s", ms=3, label=labels[1])
        for (label, value), colour in zip(a.info["limit_lines_dB"].items(), ("r", "m", "k")):
            ax.axhline(value, color=colour, ls=":", lw=1.2, label=label)
        ax.set_title(key)
        _set_level_limits(ax, [series_a[key].loc[bands, "level_dB"].to_numpy(),
                               series_b[key].loc[bands, "level_dB"].to_numpy()],
                          list(a.info["limit_lines_dB"].values()))
        resolved = (a.levels.groupby(level="band", sort=False)["resolved"].all().reindex(bands).fillna(False)
                    & b.levels.groupby(level="band", sort=False)["resolved"].all().reindex(bands).fillna(False))
        _shade_unresolved(ax, resolved.to_numpy())
        ax.set_xticks(x, _band_labels(bands), rotation=70, fontsize=7)
        ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    fig.supylabel(_ylabel(a))
    axes[0, 0].legend(fontsize=7)
    fig.supxlabel("centre frequency of one-third octave (Hz)")
    fig.tight_layout()
    return fig
