"""Support forces × site transfer functions → receiver accelerations.

The track stage gives the steel-spring forces on the tunnel invert over
(slab, section, side, time); the site model gives, for every support point of a
line, the accelerance to every receiver. This module

* removes the time-invariant part of each force (its value at the first
  instant, when the train has not yet reached the recorded slabs: the slab's
  own weight causes no vibration, and keeping it would make the start of the
  zero-padded record a spurious step);
* resamples the forces to the rate the assessment needs (zero-phase
  anti-alias filter), so that the transfer functions are evaluated on a few
  thousand frequencies rather than on every bin of the dynamics' output step;
* evaluates the transfer functions exactly on the FFT bins of the padded
  record and convolves (:func:`fstopt.site.receiver_response`), keeping the
  free-vibration tail so that every record ends at rest.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

# The highest JGJ/T 170 band is 200 Hz (upper edge 224 Hz): 500 samples per
# second keep it below the Nyquist frequency with room for the anti-alias filter.
DEFAULT_SAMPLE_RATE_HZ = 500.0


def dynamic_support_forces(track_response, *, sample_rate_hz: float = DEFAULT_SAMPLE_RATE_HZ) -> xr.DataArray:
    """The vertical steel-spring forces minus their initial values, resampled.

    Returns
    -------
    xarray.DataArray
        (slab, section, side, time) [N], positive pushing the invert down (+z).
    """
    from scipy.signal import resample_poly

    forces = track_response.spring_force
    if "component" in forces.dims:
        forces = forces.sel(component="vertical")
    forces = forces.transpose("slab", "section", "side", "time")
    t = np.asarray(forces["time"].values, dtype=float)
    dt = float(t[1] - t[0])
    values = forces.values - forces.values[..., :1]
    factor = int(round(1.0 / (dt * sample_rate_hz)))
    if factor > 1:
        values = resample_poly(values, up=1, down=factor, axis=-1)
        dt *= factor
    time = t[0] + dt * np.arange(values.shape[-1])
    return xr.DataArray(
        values,
        dims=forces.dims,
        coords={**{k: forces[k] for k in ("slab", "section", "side") if k in forces.coords}, "time": time},
        attrs={"units": "N", "description": "dynamic vertical steel-spring force on the invert (+z downward)"},
    )


def place_on_site(forces: xr.DataArray, support_points, line: int = 0) -> xr.DataArray:
    """Relabel the track's slabs with the site model's slab numbers.

    The track model numbers slabs from the start of its (long) track; the site
    model numbers the slabs under its own extent from 0. The site's slabs are
    laid under the middle of the recorded zone: with recorded slabs s0 … s0+n−1
    and m site slabs, track slab s0 + (n − m)//2 + j is site slab j. Forces on
    slabs beyond the site's extent are left out (the site does not model the
    ground there); site slabs with no recorded force would get none, so the
    recorded zone must cover the site: checked here.
    """
    site_slabs = np.unique(support_points.loc[support_points["line"] == line, "slab"].to_numpy())
    track_slabs = np.asarray(forces["slab"].values)
    n, m = len(track_slabs), len(site_slabs)
    if n < m:
        raise ValueError(
            f"the track records {n} slabs but the site model has {m} under line {line}: lengthen "
            "solver.record_length so that the recorded zone covers the site"
        )
    first = int(track_slabs[0]) + (n - m) // 2
    return forces.assign_coords(slab=forces["slab"].values - first + int(site_slabs[0]))


def receiver_accelerations(site_model, track_response, *, line: int = 0, method: str = "reduced",
                           sample_rate_hz: float = DEFAULT_SAMPLE_RATE_HZ, coupling: str | None = None):
    """Receiver accelerations of one pass-by.

    ``method="reduced"`` (default) convolves through the site's reduced model
    without forming the transfer tensor; ``"direct"`` evaluates the transfer
    functions by direct solves on the FFT bins (the reference, slow).

    ``coupling`` (default: the site's ``site.coupling``): ``"spring_forces"``
    applies the track's rigid-base spring forces to the invert;
    ``"slab_in_site"`` first turns them into the forces of slabs standing on
    their springs on the flexible invert (:mod:`fstopt.site.coupling`).

    Returns
    -------
    (transfer, accelerations)
        ``transfer``: (receiver, support, frequency) accelerance [m/s² per N]
        for ``"direct"``, None for ``"reduced"``; ``accelerations``:
        (receiver, time) [m/s²], including the free tail so records end at rest.
    """
    from .site import fft_frequencies, receiver_response, transfer_functions
    from .site.response import reduced_response

    forces = dynamic_support_forces(track_response, sample_rate_hz=sample_rate_hz)
    forces = place_on_site(forces, site_model.support_points, line=line)
    if coupling is None:
        coupling = getattr(site_model.site, "coupling", "spring_forces")
    n_keep = None
    if coupling == "slab_in_site":
        from .site.coupling import coupled_support_forces
        from .track.slab import slab_modes

        forces = coupled_support_forces(site_model, slab_modes(site_model.track.slab), forces, line=line,
                                        method=method)
        n_keep = forces.sizes["time"]  # already zero-padded: the length the default coupling returns
    elif coupling != "spring_forces":
        raise ValueError(f"unknown coupling {coupling!r}; use 'spring_forces' or 'slab_in_site'")
    if method == "reduced":
        return None, reduced_response(site_model, forces, line=line, keep_tail=True).isel(time=slice(0, n_keep))
    t = forces["time"].values
    freqs = fft_frequencies(len(t), float(t[1] - t[0]))
    transfer = transfer_functions(site_model, freqs, method=method, line=line)
    return transfer, receiver_response(transfer, forces, keep_tail=True).isel(time=slice(0, n_keep))
