"""Static solves by the rail/support Schur complement against a general sparse LU of the same stiffness."""

import numpy as np
import pytest
import scipy.sparse.linalg as spl

from fstopt.config.track import Track
from fstopt.track.flexibility import TrackFlexibility
from fstopt.track.model import build_track


def rail_dofs(tm):
    return sum(size for name, (_, size) in tm.blocks().items() if name.startswith("rail."))


@pytest.mark.parametrize("support, spatial", [("rigid", False), ("floating_slab", False), ("floating_slab", True),
                                              ("discrete_blocks", True)])
def test_schur_solve_equals_a_sparse_lu(support, spatial):
    overrides = {"support": support}
    if support == "discrete_blocks":
        overrides["block"] = {"preset": "rose_block"}
    tm = build_track(Track(preset="seed_fst", **overrides), 60 * 0.595, 90, spatial=spatial)
    _, _, k = tm.matrices()
    rng = np.random.default_rng(3)
    rhs = rng.standard_normal((k.shape[0], 5))
    expected = spl.splu(k.tocsc()).solve(rhs)
    flex = TrackFlexibility(k, rail_dofs(tm))
    got = flex.solve(rhs)
    assert np.max(np.abs(got - expected)) <= 1e-10 * np.max(np.abs(expected))
    # one vector in, one vector out
    one = flex.solve(rhs[:, 2])
    assert one.shape == (k.shape[0],)
    assert np.max(np.abs(one - expected[:, 2])) <= 1e-10 * np.max(np.abs(expected))


def test_rail_count_is_checked():
    tm = build_track(Track(preset="seed_fst", support="rigid"), 20 * 0.595, 30)
    _, _, k = tm.matrices()
    with pytest.raises(ValueError, match="n_rail"):
        TrackFlexibility(k, 0)
