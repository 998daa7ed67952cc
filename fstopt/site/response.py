"""Receiver accelerations from support-force histories, by FFT multiplication.

a_r(t) = Σ_s h_rs * F_s(t) is evaluated as A_r(f_k) = Σ_s H_rs(f_k) F_s(f_k) on
the bins f_k = k / (N Δt) of a real FFT of length N, then transformed back.
The product of two FFTs is a *circular* convolution: the forces are therefore
zero-padded from n_t to N ≥ n_t + ⌈tail / Δt⌉ samples, so that the response
that rings on after the last force sample (the tail, 2 s by default, in which a
4 Hz mode with 5 % damping decays by e^(−ξωt) = e^(−2.5) ≈ 0.08; lengthen it for
more lightly damped sites) does not wrap around onto the start of the record.

If the transfer functions were computed exactly on those bins they are used as
they are; otherwise they are interpolated linearly (real and imaginary parts)
from their own grid, and set to zero above its highest frequency (the
response is band-limited to it, and this is recorded in the attributes).

Forces are positive downward on the invert (+z, the spring in compression
pushing on the tunnel), the project's sign convention.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy import fft as sfft


def fft_frequencies(n_time: int, dt_s: float, *, tail_s: float = 2.0) -> np.ndarray:
    """The bins [Hz] on which :func:`receiver_response` evaluates the transfer for a record of ``n_time`` samples.

    Computing the transfer functions on exactly these frequencies avoids interpolation.
    """
    n = _padded_length(n_time, dt_s, tail_s)
    return np.fft.rfftfreq(n, dt_s)


def _padded_length(n_time: int, dt_s: float, tail_s: float) -> int:
    return int(sfft.next_fast_len(int(n_time + np.ceil(tail_s / dt_s)), real=True))


def _time_step(forces: xr.DataArray) -> float:
    if "time" not in forces.dims:
        raise ValueError("support forces need a 'time' dimension")
    t = np.asarray(forces["time"].values, dtype=float)
    if t.size < 2:
        raise ValueError("support forces need at least two time samples")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0.0):
        raise ValueError("support forces must be sampled at a constant time step")
    return float(dt[0])


def align_forces(forces: xr.DataArray, supports) -> tuple[np.ndarray, int]:
    """Forces (n_supports, n_time) in the order of ``supports`` (a DataFrame or coordinates).

    ``forces`` has dims (slab, section, side, time) as the track model writes
    them, or (support, time) with slab, section and side coordinates. Forces
    at supports the site does not contain (outside the model) are dropped;
    supports without a force get zero.

    Returns
    -------
    tuple
        (array, number of force histories dropped).
    """
    keys = ("slab", "section", "side")
    if all(k in forces.dims for k in keys):
        stacked = forces.stack(support=keys).transpose("support", "time")
        labels = list(zip(*(stacked[k].values for k in keys)))
        values = stacked.values
    elif "support" in forces.dims and all(k in forces.coords for k in keys):
        f = forces.transpose("support", "time")
        labels = list(zip(*(f[k].values for k in keys)))
        values = f.values
    else:
        raise ValueError(
            "support forces must be labelled: dims (slab, section, side, time), or (support, time) with "
            "slab, section and side coordinates"
        )
    index = {tuple(int(v) for v in lab): i for i, lab in enumerate(labels)}
    want = [tuple(int(v) for v in row) for row in zip(*(np.asarray(supports[k]) for k in keys))]
    out = np.zeros((len(want), values.shape[1]))
    used = 0
    for j, lab in enumerate(want):
        i = index.get(lab)
        if i is not None:
            out[j] = values[i]
            used += 1
    return out, len(labels) - used


def support_spectra(model, support_forces: xr.DataArray, *, line: int = 0, tail_s: float = 2.0):
    """The forces of one line's supports in the site, zero-padded and transformed: the input
    of every frequency-domain response.

    Returns
    -------
    (dt, cols, sup, dropped, n_t, n, bins, spectra)
        Time step [s]; the line's support columns and their rows of ``support_points``; how
        many force labels lie outside the site; record and padded lengths; the rFFT bins
        [Hz]; the (support, bin) spectra.
    """
    dt = _time_step(support_forces)
    cols = model.support_columns(line)
    sup = model.support_points.iloc[cols]
    forces, dropped = align_forces(support_forces, sup)
    n_t = forces.shape[1]
    n = _padded_length(n_t, dt, tail_s)
    bins = np.fft.rfftfreq(n, dt)
    return dt, cols, sup, dropped, n_t, n, bins, sfft.rfft(forces, n=n, axis=1)


def reduced_response(model, support_forces: xr.DataArray, *, line: int = 0, tail_s: float = 2.0,
                     keep_tail: bool = False) -> xr.DataArray:
    """Receiver accelerations straight from the reduced model (no transfer tensor formed).

    Same result and method as ``receiver_response(transfer_functions(model,
    fft_frequencies(...), line=line), support_forces)``, but the forces are
    projected on the reduced model's inputs first, so the cost per frequency is
    poles × (supports + receivers) instead of poles × supports × receivers.

    Parameters
    ----------
    model
        A built :class:`~fstopt.site.model.SiteModel`.
    support_forces
        As for :func:`receiver_response`.
    line
        The line the forces act on.

    Returns
    -------
    xarray.DataArray
        dims (receiver, time), m/s².
    """
    dt, cols, sup, dropped, n_t, n, bins, Fw = support_spectra(model, support_forces, line=line, tail_s=tail_s)
    Aw = np.zeros((len(model.receivers), bins.size), dtype=np.complex128)
    pos = bins > 0
    w = 2.0 * np.pi * bins[pos]
    Aw[:, pos] = -(w**2) * model.reduced.response(bins[pos], Fw[:, pos], cols)
    a = sfft.irfft(Aw, n=n, axis=1)
    keep = n if keep_tail else n_t
    t0 = float(support_forces["time"].values[0])
    r = model.receivers
    return xr.DataArray(
        a[:, :keep], dims=("receiver", "time"),
        coords={"receiver": r["name"].to_numpy(), "time": t0 + dt * np.arange(keep),
                "point": ("receiver", r["point"].to_numpy()), "floor": ("receiver", r["floor"].to_numpy()),
                "direction": ("receiver", r["direction"].to_numpy())},
        name="acceleration",
        attrs={
            "units": "m/s^2",
            "method": f"reduced model, FFT multiplication, zero-padded from {n_t} to {n} samples",
            "valid_up_to_hz": float(model.valid_up_to_hz),
            "forces_dropped_outside_site": int(dropped),
        },
    )


def receiver_response(transfer: xr.DataArray, support_forces: xr.DataArray, *, tail_s: float = 2.0,
                      keep_tail: bool = False) -> xr.DataArray:
    """Receiver accelerations [m/s²] from support forces [N] through accelerances.

    Parameters
    ----------
    transfer
        Accelerance (receiver, support, frequency) from
        :func:`fstopt.site.transfer_functions`, for the line the forces act on.
    support_forces
        Force histories [N], positive downward on the invert; dims (slab,
        section, side, time) or (support, time) with those coordinates, and a
        uniformly sampled ``time`` coordinate [s].
    tail_s
        Zero padding after the record [s] against wrap-around.
    keep_tail
        Return the padded tail as well (the free vibration after the last sample).

    Returns
    -------
    xarray.DataArray
        dims (receiver, time), m/s².
    """
    dt = _time_step(support_forces)
    if "line" in transfer.coords and np.unique(transfer["line"].values).size > 1:
        raise ValueError(
            "the transfer functions cover several lines, whose springs share (slab, section, side) labels; "
            "compute them for the line the forces act on (transfer_functions(..., line=k))"
        )
    sup = {k: transfer[k].values for k in ("slab", "section", "side")}
    F, dropped = align_forces(support_forces, sup)
    n_t = F.shape[1]
    n = _padded_length(n_t, dt, tail_s)
    bins = np.fft.rfftfreq(n, dt)
    Fw = sfft.rfft(F, n=n, axis=1)
    f_tr = np.asarray(transfer["frequency"].values, dtype=float)
    H = np.asarray(transfer.values)
    if f_tr.size == bins.size and np.allclose(f_tr, bins, rtol=1e-9, atol=1e-12):
        Hb = H
        interpolated = False
    else:
        Hb = np.zeros(H.shape[:2] + (bins.size,), dtype=np.complex128)
        inside = bins <= f_tr.max() * (1 + 1e-12)
        order = np.argsort(f_tr)
        fs, Hs = f_tr[order], H[:, :, order]
        flat = Hs.reshape(-1, fs.size)
        re = np.array([np.interp(bins[inside], fs, row.real) for row in flat])
        im = np.array([np.interp(bins[inside], fs, row.imag) for row in flat])
        Hb[:, :, inside] = (re + 1j * im).reshape(H.shape[:2] + (int(inside.sum()),))
        interpolated = True
    Aw = np.einsum("rsf,sf->rf", Hb, Fw)
    a = sfft.irfft(Aw, n=n, axis=1)
    keep = n if keep_tail else n_t
    t0 = float(support_forces["time"].values[0])
    time = t0 + dt * np.arange(keep)
    coords = {"receiver": transfer["receiver"].values, "time": time}
    for c in transfer.coords:
        if c not in ("receiver", "support", "frequency") and transfer[c].dims == ("receiver",):
            coords[c] = ("receiver", transfer[c].values)
    return xr.DataArray(
        a[:, :keep], dims=("receiver", "time"), coords=coords, name="acceleration",
        attrs={
            "units": "m/s^2",
            "method": f"FFT multiplication, zero-padded from {n_t} to {n} samples",
            "transfer_interpolated": int(interpolated),
            "band_limit_hz": float(f_tr.max()),
            "valid_up_to_hz": float(transfer.attrs.get("valid_up_to_hz", np.nan)),
            "forces_dropped_outside_site": int(dropped),
        },
    )
