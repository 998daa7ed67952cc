"""site.coupling: validation, hashes, and the pipeline hook choosing the coupling."""

import numpy as np
import pytest
import xarray as xr

import fstopt
from fstopt.config.errors import InputError
from fstopt.config.site import Site
from fstopt.dynamics.response import TrackResponse
from fstopt.response import receiver_accelerations
from fstopt.site import build_site
from fstopt.site.model import site_hash, track_support_layout

from test_site_common import seed_track, tiny_site

STUDY = "studies/paper_hotel.yaml"


def test_unknown_coupling_is_refused_naming_the_field_and_the_choices():
    from pathlib import Path

    study = Path(__file__).resolve().parents[1] / STUDY
    with pytest.raises(InputError) as err:
        fstopt.load_scenario(study, set={"site.coupling": "slabs"})
    msg = str(err.value)
    assert "site.coupling" in msg and "spring_forces" in msg and "slab_in_site" in msg and "slabs" in msg


def test_default_coupling_leaves_dumps_and_the_site_hash_unchanged():
    a = Site(preset="seed_hotel")
    b = Site(preset="seed_hotel", coupling="slab_in_site")
    assert a.coupling == "spring_forces"
    assert "coupling" not in a.model_dump(mode="json")  # inputs written before the field hash the same
    assert b.model_dump(mode="json")["coupling"] == "slab_in_site"
    assert Site.model_validate(b.model_dump(mode="json")) == b
    layout = track_support_layout(a, seed_track())
    assert site_hash(a, layout) == site_hash(b, layout)  # the same FE site, the same cache


def test_receiver_accelerations_follow_the_sites_coupling(tmp_path):
    model = build_site(tiny_site(), seed_track(), cache_dir=tmp_path, progress=False)
    dt, n = 1e-3, 1500
    t = dt * (np.arange(n) + 1)
    # the rigid-base spring forces of two recorded slabs (the static load first, then a pulse)
    data = np.full((2, 22, 2, n), 30e3)
    data[:, 2:6, :, :] += 1e4 * np.exp(-0.5 * ((t - 0.6) / 0.05) ** 2)
    ds = xr.Dataset({"spring_force": (("slab", "section", "side", "time"), data)},
                    coords={"slab": [4, 5], "section": np.arange(22), "side": [0, 1], "time": t})
    track = TrackResponse(ds)
    _, a_default = receiver_accelerations(model, track)
    _, a_spring = receiver_accelerations(model, track, coupling="spring_forces")
    _, a_slab = receiver_accelerations(model, track, coupling="slab_in_site")
    np.testing.assert_array_equal(a_default.values, a_spring.values)
    assert a_slab.sizes == a_default.sizes
    assert not np.allclose(a_slab.values, a_default.values, rtol=1e-6, atol=0)
    model.site.coupling = "slab_in_site"  # validated on assignment
    _, a_site = receiver_accelerations(model, track)
    np.testing.assert_array_equal(a_site.values, a_slab.values)
    with pytest.raises(ValueError, match="unknown coupling"):
        receiver_accelerations(model, track, coupling="fasteners")
