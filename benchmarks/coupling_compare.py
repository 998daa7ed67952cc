"""The two couplings of the track to the site on the paper case: spring forces on a rigid-base track
(default) against the seed's slabs on their springs on the flexible invert.

    FSTOPT_CACHE=<site cache folder> python benchmarks/coupling_compare.py --out results/coupling

Runs the track stage of studies/paper_hotel.yaml (or reads a saved ``track_response.nc``
with ``--track``), builds the site (its default reduced model from the cache, or built),
builds or reads the support model (the invert receptance at the springs), then computes the
receivers with both couplings and writes ``coupling_compare.json`` and ``coupling_compare.md``:
VL_max per floor, band levels at the receivers, the invert spring forces' band spectra, and a
consistency check of the recorded fastener and spring forces (eq. (1) against eq. (2) of
fstopt.site.coupling).
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

import numpy as np

from common import machine

import fstopt
from fstopt.assess import assess, bands
from fstopt.response import dynamic_support_forces, place_on_site, receiver_accelerations
from fstopt.site import build_site
from fstopt.site.coupling import coupled_support_forces, substructure_spring_forces, support_model
from fstopt.track.slab import slab_modes

STUDY = Path(__file__).resolve().parents[1] / "studies" / "paper_hotel.yaml"


def peak_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2


def band_power(x, dt, table):
    """Σ over rows of the energy of each row in each band (rows: forces, time along axis 1)."""
    n = x.shape[1]
    X = np.fft.rfft(x, axis=1) * dt
    f = np.fft.rfftfreq(n, dt)
    e = np.abs(X) ** 2
    out = []
    for lo, hi in zip(table["lower_Hz"], table["upper_Hz"]):
        sel = (f >= lo) & (f < hi)
        out.append(e[:, sel].sum())
    return np.array(out)


def fastener_check(track_response, slab, scenario, site, line=0):
    """Eq. (1) with H = 0 on the recorded fastener forces against the recorded spring forces.

    For the site slabs whose every fastener is recorded: the largest spectral error up to
    100 Hz relative to the largest spring-force amplitude.
    """
    ds = track_response.dataset
    ff = ds["fastener_force"]
    x_f = ds["fastener_x_m"].values
    p0_all = dynamic_support_forces(track_response)
    dt = float(p0_all["time"].values[1] - p0_all["time"].values[0])
    from scipy.signal import resample_poly

    t = ds["time"].values
    factor = int(round(dt / float(t[1] - t[0])))
    ffv = ff.values - ff.values[..., :1]
    if factor > 1:
        ffv = resample_poly(ffv, up=1, down=factor, axis=-1)
    rail_y = np.array([-scenario.track.gauge_half, scenario.track.gauge_half])
    n = p0_all.sizes["time"]
    freqs = np.fft.rfftfreq(n, dt)
    use = (freqs > 0) & (freqs <= 100.0)
    out = []
    for s in p0_all["slab"].values:
        x0 = float(s) * slab.length_m
        on = (x_f >= x0) & (x_f < x0 + slab.length_m)
        expected = int(round(slab.length_m / scenario.track.fastener.spacing))
        if on.sum() != expected:
            continue
        psi_f = np.vstack([slab.shapes(x_f[on] - x0, y) for y in rail_y])
        F = np.vstack([ffv[r][on] for r in range(len(rail_y))])
        Fw = np.fft.rfft(F, axis=1)[:, use]
        p = substructure_spring_forces(slab, psi_f, None, Fw, freqs[use])
        rec = p0_all.sel(slab=s).values.reshape(-1, n)  # (section, side) order
        order = slab.springs["section"].to_numpy() * 2 + slab.springs["side"].to_numpy()
        P0 = np.fft.rfft(rec[order], axis=1)[:, use]
        out.append(float(np.abs(p - P0).max() / np.abs(P0).max()))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="results/coupling")
    parser.add_argument("--speed", default="80 km/h")
    parser.add_argument("--track", default=None, help="a saved track_response.nc of the same case")
    parser.add_argument("--wait", action="store_true", help="wait for the default reduced model in the cache")
    parser.add_argument("--check-hz", nargs="*", type=float, default=[],
                        help="frequencies at which to check the support model's H against direct solves")
    args = parser.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    info = {"machine": machine(), "speed": args.speed}
    print(info["machine"], flush=True)
    scenario = fstopt.load_scenario(STUDY, set={"train.speed": args.speed})

    t0 = time.perf_counter()
    if args.track:
        import xarray as xr

        from fstopt.dynamics.response import TrackResponse

        track = TrackResponse(xr.load_dataset(args.track))
        info["time_track_s"] = None
    else:
        track = fstopt.simulate(scenario, stages="track", progress=False).track
        info["time_track_s"] = time.perf_counter() - t0
        track.save(out / "track")  # track_response.nc for a rerun with --track

    t = time.perf_counter()
    site = build_site(scenario.site, scenario.track, progress=True, reduce=False)
    slab = slab_modes(scenario.track.slab)
    red_s = support_model(site, line=0, progress=True)
    info["time_support_model_s"] = time.perf_counter() - t
    info["support_model"] = {"size": int(red_s.size), "expansion_hz": [round(float(f), 2) for f in red_s.expansion_hz],
                             "checks": red_s.checks.to_dict("list"), "timings_s": red_s.timings_s,
                             "frequency_range_hz": list(red_s.frequency_range_hz)}
    info["peak_memory_after_support_model_GB"] = peak_gb()
    print(json.dumps(info["support_model"], default=float), flush=True)
    if args.check_hz:
        from fstopt.site.coupling import support_receptance

        t = time.perf_counter()
        H_red = support_receptance(site, args.check_hz, method="reduced")
        H_dir = support_receptance(site, args.check_hz, method="direct")
        err = np.linalg.norm(H_red - H_dir, axis=1) / np.linalg.norm(H_dir, axis=1)  # per column
        info["support_model_direct_check"] = {
            "frequency_hz": list(args.check_hz), "max_column_error": [float(e.max()) for e in err],
            "max_entry_error_of_peak": [float(np.abs(a - b).max() / np.abs(b).max()) for a, b in zip(H_red, H_dir)],
            "time_s": time.perf_counter() - t}
        print(json.dumps(info["support_model_direct_check"]), flush=True)

    from fstopt.site.cache import reduced_path

    while args.wait and not reduced_path(site).is_file():
        time.sleep(20)
    _ = site.reduced

    levels, overall, timing = {}, {}, {}
    for coupling in ("spring_forces", "slab_in_site"):
        t = time.perf_counter()
        _, acc = receiver_accelerations(site, track, coupling=coupling)
        timing[coupling] = time.perf_counter() - t
        res = assess(acc, scenario.assessment, resolved_up_to_hz=site.valid_up_to_hz)
        levels[coupling] = res.levels
        overall[coupling] = res.overall
    info["time_receivers_s"] = timing
    info["peak_memory_GB"] = peak_gb()

    # VL_max per floor (vertical receivers; all bands, and the resolved bands only)
    rows = []
    a, b = overall["spring_forces"], overall["slab_in_site"]
    la, lb = levels["spring_forces"], levels["slab_in_site"]
    for fl in sorted(a["floor"].unique()):
        ra, rb = a[a["floor"] == fl], b[b["floor"] == fl]
        sel_a = la[la.index.get_level_values("receiver").isin(ra.index)]
        sel_b = lb[lb.index.get_level_values("receiver").isin(rb.index)]
        res_a = sel_a[sel_a["resolved"]]["level_dB"].max()
        res_b = sel_b[sel_b["resolved"]]["level_dB"].max()
        ka, kb = sel_a["level_dB"].idxmax(), sel_b["level_dB"].idxmax()
        rows.append({"floor": int(fl), "VLmax_spring_forces_dB": float(ra["VLmax_band_dB"].max()),
                     "VLmax_slab_in_site_dB": float(rb["VLmax_band_dB"].max()),
                     "at_spring_forces": [str(ka[0]), float(ka[1])], "at_slab_in_site": [str(kb[0]), float(kb[1])],
                     "VLmax_resolved_spring_forces_dB": float(res_a), "VLmax_resolved_slab_in_site_dB": float(res_b)})
    info["vlmax_by_floor"] = rows
    info["by_receiver"] = {
        name: {c: {"VLmax_dB": float(overall[c].loc[name, "VLmax_band_dB"]),
                   "margin_dB": float(overall[c].loc[name, "margin_dB"]), "pass": bool(overall[c].loc[name, "pass"])}
               for c in overall}
        for name in a.index}
    info["verdict_changes"] = [n for n, v in info["by_receiver"].items()
                               if v["spring_forces"]["pass"] != v["slab_in_site"]["pass"]]
    diff = (lb["level_dB"] - la["level_dB"]).unstack("receiver") if "receiver" in la.index.names else None
    band_diff = lb["level_dB"].to_numpy() - la["level_dB"].to_numpy()
    resolved = la["resolved"].to_numpy()
    info["band_level_difference_dB"] = {
        "resolved_max_abs": float(np.abs(band_diff[resolved]).max()),
        "resolved_mean": float(band_diff[resolved].mean()),
        "all_max_abs": float(np.abs(band_diff).max()),
    }
    by_band = {}
    for band_hz in sorted(set(la.index.get_level_values(-1))):
        m = la.index.get_level_values(-1) == band_hz
        d = band_diff[m]
        by_band[float(band_hz)] = {"mean_dB": float(d.mean()), "min_dB": float(d.min()), "max_dB": float(d.max()),
                                   "resolved": bool(resolved[m].all())}
    info["band_level_difference_by_band_dB"] = by_band
    if diff is not None:
        diff.to_csv(out / "band_level_difference_dB.csv")

    # invert spring forces: band power of the coupled forces against the rigid-base ones
    p0 = place_on_site(dynamic_support_forces(track), site.support_points, line=0)
    p = coupled_support_forces(site, slab, p0, line=0)
    cols = site.support_columns(0)
    from fstopt.site.response import align_forces

    P0, _ = align_forces(p0, site.support_points.iloc[cols])
    dt = float(p0["time"].values[1] - p0["time"].values[0])
    P0 = np.pad(P0, ((0, 0), (0, p.sizes["time"] - P0.shape[1])))
    table = bands(1.0, 80.0)
    e0 = band_power(P0, dt, table)
    e1 = band_power(p.values, dt, table)
    r0 = band_power(P0.sum(axis=0, keepdims=True), dt, table)
    r1 = band_power(p.values.sum(axis=0, keepdims=True), dt, table)
    info["spring_force_band_ratio_dB"] = {
        float(fm): {"all_springs_dB": float(10 * np.log10(x1 / x0)), "resultant_dB": float(10 * np.log10(y1 / y0))}
        for fm, x0, x1, y0, y1 in zip(table.index, e0, e1, r0, r1)}
    info["interaction"] = {k: p.attrs[k] for k in ("interaction_up_to_hz", "max_abs_TH_at_top")}
    info["fastener_route_errors"] = fastener_check(track, slab, scenario, site)
    (out / "coupling_compare.json").write_text(json.dumps(info, indent=2, default=float) + "\n")
    print(json.dumps({k: info[k] for k in ("vlmax_by_floor", "band_level_difference_dB", "interaction",
                                           "fastener_route_errors", "time_receivers_s", "peak_memory_GB")},
                     indent=1, default=float))


if __name__ == "__main__":
    main()
