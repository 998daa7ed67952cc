"""assess(): standards, limits, margins, resolved bands, VDV, secondary noise, summary and figures."""

import json

import matplotlib
import numpy as np
import pytest
import xarray as xr
from pydantic import ValidationError

from fstopt.assess import assess, limit_table, limits, noise_limit, plot_comparison, vdv, vdv_total, weighting
from fstopt.config.assessment import Assessment
from fstopt.config.errors import InputError, format_validation_error

matplotlib.use("Agg")

A0 = 1e-6


def tones(fs, duration, spec, floors=None, directions=None):
    """Receivers made of steady sines with whole cycles in the record: {name: [(f_hz, a_rms), ...]}."""
    t = np.arange(int(fs * duration)) / fs
    data = [sum(np.sqrt(2) * a * np.sin(2 * np.pi * f * t + 0.7 * k) for k, (f, a) in enumerate(parts))
            for parts in spec.values()]
    coords = {"receiver": list(spec), "time": t}
    if floors is not None:
        coords["floor"] = ("receiver", floors)
    if directions is not None:
        coords["direction"] = ("receiver", directions)
    return xr.DataArray(np.array(data), dims=("receiver", "time"), coords=coords, attrs={"units": "m/s^2"})


@pytest.fixture(scope="module")
def two_floors():
    # F1: 20 Hz at 60 dB (weighted 56 dB); F2: 50 Hz at 80 dB (weighted 68 dB); both a 40 dB tone at 8 Hz.
    acc = tones(1000.0, 8.0, {"F1": [(20.0, 1e-3), (8.0, 1e-4)], "F2": [(50.0, 1e-2), (8.0, 1e-4)]},
                floors=[1, 2], directions=["z", "z"])
    return acc, assess(acc, Assessment(), resolved_up_to_hz=50.0)


def test_jgj_t170_levels_limits_and_margins(two_floors):
    _, res = two_floors
    lv = res.levels
    assert lv.loc[("F1", 20.0), "level_dB"] == pytest.approx(56.0, abs=0.01)
    assert lv.loc[("F2", 50.0), "level_dB"] == pytest.approx(68.0, abs=0.01)
    assert lv.loc[("F2", 8.0), "level_dB"] == pytest.approx(40.0, abs=0.01)
    assert (lv["limit_dB"] == 62.0).all()  # zone 1, night
    np.testing.assert_allclose(lv["margin_dB"], 62.0 - lv["level_dB"])
    # Bands whose upper edge passes 50 Hz are not resolved: from the 50 Hz band (44.7-56.2 Hz) up.
    unresolved = sorted(lv.loc[~lv["resolved"], "nominal_Hz"].unique())
    assert unresolved == [50, 63, 80, 100, 125, 160, 200]
    ov = res.overall
    assert ov.loc["F1", "worst_band_Hz"] == 20.0 and ov.loc["F1", "margin_dB"] == pytest.approx(6.0, abs=0.01)
    assert ov.loc["F2", "worst_band_Hz"] == 50.0 and bool(ov.loc["F2", "pass"]) is False
    assert ov.loc["F2", "margin_resolved_dB"] == pytest.approx(22.0, abs=0.01)  # its 8 Hz tone


def test_summary_headline_numbers_and_json(two_floors):
    _, res = two_floors
    s = res.summary()
    json.dumps(s)  # plain JSON: no NaN, no numpy scalars
    assert s["VLmax_dB"] == pytest.approx(68.0, abs=0.01)
    assert s["worst_receiver"] == "F2" and s["worst_band_Hz"] == 50.0
    assert s["margin_dB"] == pytest.approx(-6.0, abs=0.01) and s["pass"] is False
    assert s["all_bands_resolved"] is False and s["unresolved_bands_Hz"][0] == 50.0
    assert s["margin_resolved_bands_dB"] == pytest.approx(6.0, abs=0.01) and s["pass_resolved_bands"] is True
    assert s["receivers"]["F1"]["pass"] is True and s["receivers"]["F1"]["floor"] == 1
    assert s["assessment_zone"] == 1 and s["limit_dB"] == 62.0
    assert s["band_method"] == "fft" and s["running_rms_window_s"] == 1.0
    assert s["lowest_band_bins"] == pytest.approx(0.9187 * 8.0, rel=1e-3)


def test_valid_frequency_is_read_from_the_record(two_floors):
    acc, res = two_floors
    from_attrs = assess(acc.assign_attrs(valid_up_to_hz=50.0), Assessment())
    assert from_attrs.resolved_up_to_hz == 50.0
    assert (from_attrs.levels["resolved"] == res.levels["resolved"]).all()


def test_no_verdict_when_no_band_is_resolved(two_floors):
    acc, _ = two_floors
    s = assess(acc, Assessment(), resolved_up_to_hz=3.0).summary()
    assert s["all_bands_resolved"] is False and len(s["unresolved_bands_Hz"]) == 18
    assert s["margin_resolved_bands_dB"] is None and s["pass_resolved_bands"] is None
    json.dumps(s)


def test_gb10070_vlz_is_the_z_weighted_running_sum():
    fs, duration = 200.0, 16.0  # the 1 Hz band needs 15.2 s
    a1, a2 = 2e-3, 1e-2
    acc = tones(fs, duration, {"p": [(8.0, a1), (32.0, a2)]})
    res = assess(acc, Assessment(standard="gb10070", zone=1, period="night"))
    # Z weighting: 0 dB at 8 Hz, -12 dB in the 31.5 Hz band.
    expected = 10 * np.log10((a1**2 + a2**2 * 10 ** (-12 / 10)) / A0**2)
    s = res.summary()
    assert s["VLzmax_dB"] == pytest.approx(expected, abs=0.01)
    assert s["limit_dB"] == 67.0 and s["margin_dB"] == pytest.approx(67.0 - expected, abs=0.01)
    assert res.bands["nominal_Hz"].iloc[0] == 1.0 and res.bands["nominal_Hz"].iloc[-1] == 80.0
    assert "secondary_noise_LAmax_dBA" not in s  # GB 10070 sets no noise limit


def test_fta_velocity_level_and_vc_curve():
    f = 20.0
    v_rms = 2.54e-8 * 10 ** (70.0 / 20)  # 70 VdB
    acc = tones(1000.0, 8.0, {"room": [(f, v_rms * 2 * np.pi * f)]})
    res = assess(acc, Assessment(standard="fta", zone=2, events="frequent"))
    s = res.summary()
    assert s["Lv_max_VdB"] == pytest.approx(70.0, abs=0.01)
    assert s["limit_dB"] == 72.0 and s["margin_dB"] == pytest.approx(2.0, abs=0.01) and s["pass"] is True
    assert s["assessment_events"] == "frequent"
    vc = assess(acc, Assessment(standard="fta", zone="vc-c"))
    assert vc.config.zone == "VC-C"
    assert vc.levels["limit_dB"].unique().tolist() == [pytest.approx(20 * np.log10(500.0))]  # 54 VdB
    assert vc.summary()["Lv_band_max_VdB"] == pytest.approx(70.0, abs=0.01)
    assert vc.summary()["margin_dB"] == pytest.approx(20 * np.log10(500.0) - 70.0, abs=0.01)


def test_limit_tables():
    assert [limits("jgj_t170", z, "night") for z in range(5)] == [62, 62, 67, 72, 72]
    assert [limits("jgj_t170", z, "day") for z in range(5)] == [65, 65, 70, 75, 75]
    assert [limits("gb10070", z, "day") for z in range(6)] == [65, 70, 75, 75, 75, 80]
    assert [limits("gb10070", z, "night") for z in range(6)] == [65, 67, 72, 72, 72, 80]
    assert limits("fta", 2, events="infrequent") == 80 and limits("fta", 3, events="frequent") == 75
    assert limits("fta", 1) == 65
    # VC criteria in VdB as the FTA manual lists them, rounded to whole dB: 66, 60, 54, 48, 42.
    np.testing.assert_allclose([limits("fta", f"VC-{c}") for c in "ABCDE"], [66, 60, 54, 48, 42], atol=0.5)
    np.testing.assert_allclose(limit_table("vc")["velocity_uin_s"], [2000, 1000, 500, 250, 125])
    assert noise_limit("jgj_t170", 1, "night") == 35 and noise_limit("fta", 2) == 35
    for name in ("jgj_t170", "gb10070", "fta", "vc", "bs6472"):
        assert limit_table(name).attrs["source"]


def test_unknown_standard_zone_and_period_suggest_the_nearest():
    with pytest.raises(InputError, match=r"standard.*'gb1007'.*did you mean 'gb10070'"):
        limits("gb1007", 1)
    with pytest.raises(InputError, match=r"zone: 6 is not a zone of jgj_t170; did you mean 4"):
        limits("jgj_t170", 6)
    with pytest.raises(InputError, match="did you mean 'VC-E'"):
        limits("fta", "VC-F")
    with pytest.raises(InputError, match="did you mean 'night'"):
        limits("jgj_t170", 1, "nite")
    with pytest.raises(ValidationError) as err:
        Assessment(standard="gb10070", zone=8)
    message = str(format_validation_error(err.value, Assessment))
    assert "field 'zone'" in message and "did you mean 5" in message
    with pytest.raises(ValidationError, match="did you mean 'wb'"):
        Assessment(weighting="wbb")


def test_vertical_standard_leaves_horizontal_receivers_out():
    acc = tones(1000.0, 8.0, {"a": [(20.0, 1e-3)], "b": [(50.0, 1e-1)]}, directions=["z", "x"])
    res = assess(acc, Assessment())
    assert res.levels.index.get_level_values("receiver").unique().tolist() == ["a"]
    s = res.summary()
    assert s["excluded_receivers"] == ["b"] and s["VLmax_dB"] == pytest.approx(56.0, abs=0.01)
    assert res.vdv.loc["b", "weighting"] == "wd"  # still reported, with the horizontal weighting
    with pytest.raises(InputError, match="vertical vibration only and no receiver has direction 'z'"):
        assess(acc.sel(receiver=["b"]), Assessment())
    # FTA takes any direction; the VDV then uses Wd on the horizontal receiver.
    res = assess(acc, Assessment(standard="fta", zone=2))
    assert res.overall.loc["b", "VDV_weighting"] == "wd" and res.overall.loc["a", "VDV_weighting"] == "wb"


def _wb_magnitude(f):
    """|Wb(f)| from the BS 6841 polynomial form (K = 0.4) with the band limits, written out here."""
    s = 2j * np.pi * f
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * x for x in (0.4, 100.0, 16.0, 16.0, 2.5, 4.0))
    q = 1 / np.sqrt(2)
    hb = 1 / (1 + w1 / (q * s) + (w1 / s) ** 2) / (1 + s / (q * w2) + (s / w2) ** 2)
    num = 0.4 * (1 + s / w3) * (1 + s / (0.9 * w5) + (s / w5) ** 2) * w4**2 * w6**2
    den = (s**2 + s * w4 / 0.55 + w4**2) * (s**2 + s * w6 / 0.95 + w6**2)
    return abs(hb * num / den)


def test_vdv_of_a_slowly_tapered_sine():
    fs, duration, amp, f = 1000.0, 20.0, 0.05, 8.0
    t = np.arange(int(fs * duration)) / fs
    w = np.sin(0.5 * np.pi * np.clip(t / 3, 0, 1)) ** 2 * np.sin(0.5 * np.pi * np.clip((duration - t) / 3, 0, 1)) ** 2
    acc = xr.DataArray((amp * w * np.sin(2 * np.pi * f * t))[None], dims=("receiver", "time"),
                       coords={"receiver": ["r"], "time": t})
    # ∫ (|Wb| A w sin ωt)⁴ dt = |Wb|⁴ A⁴ (3/8) ∫ w⁴ dt for an envelope slow against the period.
    expected = (_wb_magnitude(f) ** 4 * amp**4 * 3 / 8 * np.trapezoid(w**4, t)) ** 0.25
    assert vdv(acc).loc["r", "VDV_m_s1.75"] == pytest.approx(expected, rel=2e-3)
    assert vdv_total(0.1, 16) == pytest.approx(0.2)


def test_secondary_noise_radiation_and_hj453():
    f = 64.0  # in the 63 Hz band
    v_rms = 1e-5  # m/s
    acc = tones(1000.0, 8.0, {"floor": [(f, v_rms * 2 * np.pi * f)]})
    res = assess(acc, Assessment())
    # Radiation: Lp = 10 lg(4 (ρc)² σ S v² / (A p0²)), A = 0.161 V / T (Sabine), defaults S = 32 m², V = 44.8 m³,
    # T = 0.8 s, σ = 1; then the IEC 61672 A-weighting at 63 Hz, -26.2 dB.
    rho_c = 1.204 * 343.2
    area = 0.161 * 44.8 / 0.8
    lp = 10 * np.log10(4 * rho_c**2 * 1.0 * 32.0 * v_rms**2 / (area * (2e-5) ** 2))
    assert res.noise.loc[("floor", 63.0), "Lp_dB"] == pytest.approx(lp, abs=0.01)
    assert res.overall.loc["floor", "noise_LAmax_dBA"] == pytest.approx(lp - 26.2, abs=0.06)
    assert res.overall.loc["floor", "noise_limit_dBA"] == 35.0
    hj = assess(acc, Assessment(secondary_noise={"method": "hj453"}))
    assert hj.noise.loc[("floor", 63.0), "Lp_dB"] == pytest.approx(20 * np.log10(v_rms / 1e-9) - 22.0, abs=0.01)
    assert "hj453" in hj.summary()["secondary_noise_method"]
    off = assess(acc, Assessment(secondary_noise={"enabled": False}))
    assert off.noise is None and "secondary_noise_LAmax_dBA" not in off.summary()


def test_running_rms_options_reach_the_result():
    fs, duration = 1000.0, 8.0
    t = np.arange(int(fs * duration)) / fs
    burst = np.where((t >= 3.0) & (t < 3.5), 0.01 * np.sin(2 * np.pi * 100 * t), 0.0)
    acc = xr.DataArray(burst[None], dims=("receiver", "time"), coords={"receiver": ["r"], "time": t})
    lin = assess(acc, Assessment(running_rms="linear")).levels.loc[("r", 100.0), "level_dB"]
    exp = assess(acc, Assessment(running_rms="exponential")).levels.loc[("r", 100.0), "level_dB"]
    # A 0.5 s burst in a 1 s window: linear 10 lg(0.5), exponential 10 lg(1 - e^-0.5) below the burst's rms.
    assert exp - lin == pytest.approx(10 * np.log10((1 - np.exp(-0.5)) / 0.5), abs=0.05)


def test_figures_come_from_the_result(two_floors, tmp_path):
    _, res = two_floors
    fig = res.plot_levels()
    ax = fig.axes[0]
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    assert {"F1", "F2", "night limit 62 dB", "day limit 65 dB"} <= set(lines)
    np.testing.assert_allclose(lines["F2"].get_ydata(), res.levels.xs("F2", level="receiver")["level_dB"])
    heat = res.plot_exceedance()
    image = heat.axes[0].get_images()[0].get_array()
    np.testing.assert_allclose(image[1], res.levels.xs("F2", level="receiver")["margin_dB"])
    other = assess(two_floors[0] * 2.0, Assessment())
    cmp = plot_comparison(res, other, ("80 km/h", "140 km/h"))
    panel = cmp.axes[0]
    data = [ln for ln in panel.get_lines() if ln.get_label() in ("80 km/h", "140 km/h")]
    np.testing.assert_allclose(data[1].get_ydata() - data[0].get_ydata(), 20 * np.log10(2.0), atol=1e-9)
    res.save(tmp_path)
    for name in ("levels.csv", "overall.csv", "noise.csv", "levels.png", "exceedance.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_weighting_override_and_band_range():
    acc = tones(1000.0, 8.0, {"r": [(20.0, 1e-3)]})
    res = assess(acc, Assessment(weighting="wk", fmin=8, fmax=80))
    assert res.bands.index.tolist()[0] == 8.0 and res.bands.index.tolist()[-1] == 80.0
    expected = 60.0 + weighting("wk").db(10 ** 1.3)[0]  # Wk at the exact 20 Hz mid-band frequency
    assert res.levels.loc[("r", 20.0), "level_dB"] == pytest.approx(expected, abs=0.01)
    with pytest.raises(InputError, match="not defined in bands"):
        assess(acc, Assessment(fmin=2.5, fmax=200))


def test_floor_summary_picks_the_worst_receiver_of_each_floor():
    # floor 1: A 20 Hz at 60 dB (JGJ/T 170 weighting −4 dB: 56 dB), B 8 Hz at 50 dB (0 dB: 50 dB);
    # floor 2: C 8 Hz at 66 dB. Zone 1 night limit 62 dB.
    acc = tones(1000.0, 8.0, {"A": [(20.0, 1e-3)], "B": [(8.0, 10 ** (50 / 20) * A0)],
                              "C": [(8.0, 10 ** (66 / 20) * A0)]}, floors=[1, 1, 2], directions=["z"] * 3)
    res = assess(acc, Assessment(standard="jgj_t170", zone=1, period="night"))
    table = res.floor_summary()
    assert list(table.index) == [1, 2]
    assert table.loc[1, "receiver"] == "A" and table.loc[2, "receiver"] == "C"
    assert table.loc[1, "level_dB"] == pytest.approx(56.0, abs=0.1)
    assert table.loc[1, "worst_band_Hz"] == 20.0
    assert table.loc[2, "level_dB"] == pytest.approx(66.0, abs=0.05)
    assert table.loc[2, "margin_dB"] == pytest.approx(62.0 - 66.0, abs=0.05)
    assert bool(table.loc[1, "pass"]) and not bool(table.loc[2, "pass"])


def test_the_simulate_command_prints_the_floor_verdicts():
    from fstopt.cli import _floor_table

    acc = tones(1000.0, 8.0, {"A": [(8.0, 10 ** (55 / 20) * A0)], "C": [(8.0, 10 ** (66 / 20) * A0), (63.0, 1e-3)]},
                floors=[1, 2], directions=["z"] * 2)
    res = assess(acc, Assessment(standard="jgj_t170", zone=1, period="night"), resolved_up_to_hz=31.0)
    text = _floor_table(res, res.summary())
    rows = {line.split()[0]: line.split() for line in text.splitlines()[2:] if line.strip()[:1].isdigit()}
    assert rows["1"][1] == "A" and rows["1"][-1] == "pass"
    assert rows["2"][1] == "C" and rows["2"][-1] == "FAIL"
    assert float(rows["2"][4]) == pytest.approx(62.0)  # the night limit of zone 1
    assert "not resolved" in text  # the 63 Hz tone lies above the site model's valid frequency


def test_comparison_figure_shades_the_bands_the_site_does_not_resolve():
    acc = tones(1000.0, 8.0, {"A": [(8.0, 10 ** (55 / 20) * A0)]}, floors=[1], directions=["z"])
    res = assess(acc, Assessment(standard="jgj_t170", zone=1, period="night"), resolved_up_to_hz=31.0)
    fig = plot_comparison(res, res, labels=("80 km/h", "140 km/h"))
    (span,) = fig.axes[0].patches
    bands = list(res.bands.index)
    # the 31.5 Hz band reaches 35.5 Hz, above the valid 31 Hz: shading starts there
    assert span.get_x() == pytest.approx(bands.index(31.5) - 0.5)
