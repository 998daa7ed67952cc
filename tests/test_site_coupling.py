"""Slabs on the flexible invert (site.coupling: slab_in_site) against an augmented system solved directly.

The reference is written here independently of :mod:`fstopt.site.coupling`: the
site's free dofs and the slabs' modal dofs in one sparse system, the steel
springs as Kelvin elements between the slab points (Ψ_s η) and the invert
points (the support load vectors, read as displacements by reciprocity), the
springs outside the model on rigid ground, the fastener forces on the slab
modes. It is solved directly at a few frequencies, and by Newmark in time.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import xarray as xr

from fstopt.config.track import Track
from fstopt.site import build_site
from fstopt.site.coupling import (base_stiffness, interaction_forces, site_base_stiffness, slab_in_site_response,
                                  substructure_spring_forces, support_receptance)
from fstopt.site.response import fft_frequencies
from fstopt.site.solvers import factorize
from fstopt.track.slab import slab_modes

from test_site_common import seed_track, tiny_site

FREQS = np.array([3.5, 8.0, 12.5])  # inside the tiny site's resolved band (14.6 Hz)


def short_slab_track() -> Track:
    """The seed track with 4.76 m slabs (4 sections), so that three slabs stand on the tiny site."""
    return Track.model_validate({"preset": "seed_fst", "slab": {"length": "4.76 m"}})


@pytest.fixture(scope="module")
def one_slab(tmp_path_factory):
    """Tiny site, one 25 m seed slab of which 8 of 22 sections stand inside the model."""
    track = seed_track()
    model = build_site(tiny_site(), track, cache_dir=tmp_path_factory.mktemp("c1"), progress=False, reduce=False)
    return model, slab_modes(track.slab)


@pytest.fixture(scope="module")
def three_slabs(tmp_path_factory):
    """Tiny site, three 4.76 m slabs: the first and last partly outside the model."""
    track = short_slab_track()
    site = tiny_site(supports={"track_origin_x": -3.0, "n_slabs": 3})
    model = build_site(site, track, cache_dir=tmp_path_factory.mktemp("c3"), progress=False)
    return model, slab_modes(track.slab)


# ---------------------------------------------------------------------------
# the reference: the augmented system


def _fasteners(slab, per_rail=5):
    """Fastener points on one slab (local x, y) on both rails, and their mode shapes."""
    x = (np.arange(per_rail) + 0.5) * slab.length_m / per_rail
    y = np.array([-0.7175, 0.7175])
    X, Y = np.meshgrid(x, y, indexing="ij")
    return slab.shapes(X.ravel(), Y.ravel())  # (n_fast, n_modes)


def _augmented(model, slab, line=0):
    """Matrices of site + slabs + springs, and the maps the tests read, on the site's slabs of ``line``.

    Returns a dict: K, C, M (sparse, real), psi_f (per slab), slab_dof0 (first modal dof of
    each site slab), inside (per slab: spring rows of the slab inside the model, in
    support-column order), cols (the line's support columns).
    """
    n = model.n_dofs
    nm = slab.n_modes
    cols = model.support_columns(line)
    sup = model.support_points.iloc[cols]
    slabs = np.unique(sup["slab"].to_numpy())
    N = n + nm * slabs.size
    index = {(int(a), int(b)): i for i, (a, b) in enumerate(zip(slab.springs["section"], slab.springs["side"]))}
    psi = slab.spring_shapes
    k, c = slab.spring_stiffness_n_m, slab.spring_damping_n_s_m
    # spring "strain" e_j = Ψ_s[j] η − l_jᵀ u for every spring inside the model: E (n_in × N)
    rows, cols_e, vals = [], [], []
    L = model.support_loads[:, cols].tocsc()
    for j in range(cols.size):
        lj = L[:, j]
        rows += [j] * lj.nnz
        cols_e += list(lj.indices)
        vals += list(-lj.data)
        s = int(np.searchsorted(slabs, sup["slab"].iloc[j]))
        r = index[(int(sup["section"].iloc[j]), int(sup["side"].iloc[j]))]
        rows += [j] * nm
        cols_e += list(n + s * nm + np.arange(nm))
        vals += list(psi[r])
    E = sp.csr_matrix((vals, (rows, cols_e)), shape=(cols.size, N))
    # the springs' energy on the invert side counted through E; the slab side of every spring
    # (inside or outside) is in the slab's own stiffness (SlabModes: Ω² + Ψ_sᵀ k Ψ_s), so the
    # inside springs' slab-side part, already in E, is taken out of the slab block.
    m = model.matrices
    Ks = [sp.csr_matrix(slab.stiffness)] * slabs.size
    Cs = [sp.csr_matrix(slab.damping)] * slabs.size
    blocks_K = sp.block_diag([m.stiffness] + Ks, format="csr")
    blocks_C = sp.block_diag([m.damping] + Cs, format="csr")
    inside_psi = sp.csr_matrix(E[:, n:])
    K = blocks_K + k * (E.T @ E) - k * sp.block_diag([sp.csr_matrix((n, n)), inside_psi.T @ inside_psi])
    C = blocks_C + c * (E.T @ E) - c * sp.block_diag([sp.csr_matrix((n, n)), inside_psi.T @ inside_psi])
    M = sp.block_diag([m.mass, sp.identity(nm * slabs.size)], format="csr")
    return {"K": K.tocsr(), "C": C.tocsr(), "M": M, "E": E, "n": n, "nm": nm, "slabs": slabs, "cols": cols,
            "sup": sup, "index": index}


def _solve(A, b):
    """A direct sparse solve of the complex symmetric A (one factorisation)."""
    fac = factorize(A.tocsr())
    try:
        return fac.solve(np.asarray(b, dtype=complex))
    finally:
        fac.release()


def _augmented_solve(model, slab, aug, psi_f, forces, f_hz):
    """Receiver displacements and invert spring forces for fastener forces on each site slab."""
    w = 2 * np.pi * f_hz
    A = (aug["K"] + 1j * w * aug["C"] - w * w * aug["M"]).tocsc()
    rhs = np.zeros(A.shape[0], dtype=complex)
    n, nm = aug["n"], aug["nm"]
    for s in range(aug["slabs"].size):
        rhs[n + s * nm:n + (s + 1) * nm] = psi_f.T @ forces[s]
    x = _solve(A, rhs)
    u = x[:n]
    rec = model.receiver_loads.T @ u
    ks = slab.spring_stiffness_n_m + 1j * w * slab.spring_damping_n_s_m
    p = ks * (aug["E"] @ x)  # force of each spring on the invert, + down
    return rec, p


def _rigid_base_spring_forces(slab, psi_f, f, f_hz):
    """K_s Ψ_s D⁻¹ Ψ_fᵀ f: the slab on its springs over a rigid base (all springs), closed form."""
    w = 2 * np.pi * f_hz
    D = slab.stiffness + 1j * w * slab.damping - w * w * np.eye(slab.n_modes)
    eta = np.linalg.solve(D, psi_f.T @ f)
    ks = slab.spring_stiffness_n_m + 1j * w * slab.spring_damping_n_s_m
    return ks * (slab.spring_shapes @ eta)


def _direct_receptance(model, cols, f_hz):
    S = model.support_loads[:, cols]
    return np.asarray(S.T @ _solve(model.dynamic_matrix(f_hz), S.toarray().astype(complex)))


# ---------------------------------------------------------------------------


def test_rigid_base_limit_is_the_default_couplings_spring_force(one_slab):
    """Eq. (1) with H = 0 equals the slab on its springs over a rigid base."""
    _, slab = one_slab
    rng = np.random.default_rng(1)
    psi_f = _fasteners(slab)
    F = rng.normal(size=(psi_f.shape[0], FREQS.size)) + 1j * rng.normal(size=(psi_f.shape[0], FREQS.size))
    got = substructure_spring_forces(slab, psi_f, None, F, FREQS)
    for i, f in enumerate(FREQS):
        ref = _rigid_base_spring_forces(slab, psi_f, F[:, i], f)
        assert np.abs(got[:, i] - ref).max() < 1e-9 * np.abs(ref).max()


def test_base_stiffness_form_equals_the_fastener_form(one_slab):
    """(I + T H)⁻¹ p₀ equals eq. (1) for any H (push-through identity), H here a random symmetric one."""
    _, slab = one_slab
    rng = np.random.default_rng(2)
    psi_f = _fasteners(slab)
    ns = slab.spring_shapes.shape[0]
    F = rng.normal(size=(psi_f.shape[0], FREQS.size)) + 1j * rng.normal(size=(psi_f.shape[0], FREQS.size))
    B = rng.normal(size=(FREQS.size, ns, ns)) + 1j * rng.normal(size=(FREQS.size, ns, ns))
    H = 1e-8 * (B + np.swapaxes(B, 1, 2))
    one = substructure_spring_forces(slab, psi_f, H, F, FREQS)
    p0 = np.stack([_rigid_base_spring_forces(slab, psi_f, F[:, i], f) for i, f in enumerate(FREQS)], axis=1)
    two = interaction_forces(base_stiffness(slab, FREQS), H, p0)
    assert np.abs(one - two).max() < 1e-8 * np.abs(one).max()
    # T is symmetric (reciprocal) and tends to the bare springs far above the slab's resonances.
    T = base_stiffness(slab, [2000.0])[0]
    assert np.abs(T - T.T).max() < 1e-9 * np.abs(T).max()
    ks = slab.spring_stiffness_n_m + 1j * 2 * np.pi * 2000.0 * slab.spring_damping_n_s_m
    assert np.abs(np.diag(T) / ks - 1).max() < 0.01


def test_support_receptance_from_the_support_model_matches_direct_solves(three_slabs):
    model, _ = three_slabs
    cols = model.support_columns(0)
    got = support_receptance(model, FREQS, method="reduced")
    for i, f in enumerate(FREQS):
        ref = _direct_receptance(model, cols, f)
        assert np.abs(ref - ref.T).max() < 1e-8 * np.abs(ref).max()  # reciprocity of the reference
        err = np.linalg.norm(got[i] - ref, axis=0) / np.linalg.norm(ref, axis=0)
        assert err.max() < model.site.reduction.tolerance, (f, err.max())
    # The support model is a separate file; the default model keeps its own name and key.
    from fstopt.site.cache import reduced_path

    assert reduced_path(model).is_file()
    assert reduced_path(model, "supports-line0").is_file()
    assert reduced_path(model, "supports-line0").name == f"site-{model.site_hash}-supports-line0.npz"


def test_substructure_matches_the_augmented_system_with_one_partly_covered_slab(one_slab):
    """Eq. (1) with the direct invert receptance, springs outside the model on rigid ground."""
    model, slab = one_slab
    aug = _augmented(model, slab)
    rng = np.random.default_rng(3)
    psi_f = _fasteners(slab)
    sup = aug["sup"]
    rows = [aug["index"][(int(a), int(b))] for a, b in zip(sup["section"], sup["side"])]
    ns = slab.spring_shapes.shape[0]
    for f in FREQS:
        F = rng.normal(size=psi_f.shape[0]) * 1e4
        rec, p_ref = _augmented_solve(model, slab, aug, psi_f, [F], f)
        H = np.zeros((1, ns, ns), dtype=complex)
        H[0][np.ix_(rows, rows)] = _direct_receptance(model, aug["cols"], f)
        p = substructure_spring_forces(slab, psi_f, H, F[:, None], [f])[rows, 0]
        assert np.abs(p - p_ref).max() < 1e-6 * np.abs(p_ref).max()
        # receivers from p through the site (direct): the same as the augmented system's
        u = _solve(model.dynamic_matrix(f), model.support_loads[:, aug["cols"]] @ p)
        r = model.receiver_loads.T @ u
        assert np.abs(r - rec).max() < 1e-6 * np.abs(rec).max()
        # and the check is not trivial: p differs from the rigid-base force by far more than
        # the tolerance above (measured 0.1 % of the peak on this stiff, small site)
        p0 = _rigid_base_spring_forces(slab, psi_f, F, f)[rows]
        assert np.abs(p - p0).max() > 1e-4 * np.abs(p0).max()


def test_reduced_coupling_matches_the_augmented_system_with_three_slabs(three_slabs):
    """Eq. (2) with the support model's H and the default reduced model's receivers."""
    model, slab = three_slabs
    aug = _augmented(model, slab)
    rng = np.random.default_rng(4)
    psi_f = _fasteners(slab, per_rail=4)
    sup = aug["sup"]
    T = site_base_stiffness(model, slab, FREQS)
    H = support_receptance(model, FREQS, method="reduced")
    for i, f in enumerate(FREQS):
        forces = [rng.normal(size=psi_f.shape[0]) * 1e4 for _ in aug["slabs"]]
        rec, p_ref = _augmented_solve(model, slab, aug, psi_f, forces, f)
        p0 = np.array([_rigid_base_spring_forces(slab, psi_f, forces[int(np.searchsorted(aug["slabs"], s))], f)
                       [aug["index"][(int(a), int(b))]]
                       for s, a, b in zip(sup["slab"], sup["section"], sup["side"])])
        p = interaction_forces(T[i:i + 1], H[i:i + 1], p0[:, None])[:, 0]
        # measured 1e-12 (the support model of this small site spans its support responses) and,
        # through the default reduced model, 1e-6 to 7e-5 at the receivers
        assert np.abs(p - p_ref).max() < 1e-6 * np.abs(p_ref).max()
        r = model.reduced.response([f], p[:, None], aug["cols"])[:, 0]
        assert np.abs(r - rec).max() < 1e-3 * np.abs(rec).max(), (f, np.abs(r - rec).max() / np.abs(rec).max())


def _slab_newmark(slab, psi_f, F, dt):
    """Rigid-base spring forces of one slab by average-acceleration Newmark (dense, from rest)."""
    K, C, nm = slab.stiffness, slab.damping, slab.n_modes
    a0, a1 = 4 / dt**2, 2 / dt
    Keff = K + a1 * C + a0 * np.eye(nm)
    q = np.zeros(nm)
    v = np.zeros(nm)
    a = np.zeros(nm)
    out = np.zeros((slab.spring_shapes.shape[0], F.shape[1]))
    for k in range(F.shape[1] - 1):
        rhs = psi_f.T @ F[:, k + 1] + a0 * q + (4 / dt) * v + a + C @ (a1 * q + v)
        qn = np.linalg.solve(Keff, rhs)
        an = a0 * (qn - q) - (4 / dt) * v - a
        v = v + 0.5 * dt * (a + an)
        q, a = qn, an
        out[:, k + 1] = slab.spring_shapes @ (slab.spring_stiffness_n_m * q + slab.spring_damping_n_s_m * v)
    return out


def test_time_domain_augmented_newmark_matches_the_frequency_domain_coupling(three_slabs):
    """Newmark on the augmented system driven by fastener-force histories, against
    rigid-base spring forces → (I + T H)⁻¹ → reduced receivers by FFT."""
    from fstopt.site.timedomain import newmark

    model, slab = three_slabs
    aug = _augmented(model, slab)
    dt, n_t = 0.002, 600
    t = dt * np.arange(n_t)
    psi_f = _fasteners(slab, per_rail=4)
    nf = psi_f.shape[0]
    # a Gaussian pulse passing along the slabs (σ = 0.05 s: below the resolved 14 Hz)
    hist = []
    for s in range(aug["slabs"].size):
        shape = np.exp(-0.5 * ((t - 0.3 - 0.1 * s) / 0.05) ** 2)
        shape -= shape[0]
        hist.append(np.outer(np.linspace(1.0, 2.0, nf), 2e4 * shape))
    # time domain: the augmented system, fastener forces on the slab modes
    n, nm = aug["n"], aug["nm"]
    loads = sp.lil_matrix((aug["K"].shape[0], nf * aug["slabs"].size))
    for s in range(aug["slabs"].size):
        loads[n + s * nm:n + (s + 1) * nm, s * nf:(s + 1) * nf] = psi_f.T
    outputs = sp.vstack([model.receiver_loads, sp.csr_matrix((nm * aug["slabs"].size, model.receiver_loads.shape[1]))])
    # integrated over the record and the zero-padded tail the frequency route keeps
    n_all = 2 * (fft_frequencies(n_t, dt).size - 1)
    F_all = np.pad(np.vstack(hist), ((0, 0), (0, n_all - n_t)))
    rec_nm = newmark(aug["K"], aug["M"], aug["C"], loads.tocsr(), dt, n_all - 1, F_all, outputs.tocsc())
    # frequency domain: the track model's part (rigid base), then the coupling
    p0 = np.stack([_slab_newmark(slab, psi_f, h, dt) for h in hist])  # (slab, spring, time)
    n_sec = int(slab.springs["section"].max()) + 1
    data = np.zeros((aug["slabs"].size, n_sec, 2, n_t))
    for i, (a, b) in enumerate(zip(slab.springs["section"], slab.springs["side"])):
        data[:, int(a), int(b), :] = p0[:, i, :]
    forces = xr.DataArray(data, dims=("slab", "section", "side", "time"),
                          coords={"slab": aug["slabs"], "section": np.arange(n_sec), "side": [0, 1], "time": t})
    acc, p = slab_in_site_response(model, slab, forces, keep_tail=True)
    assert acc.sizes["time"] == n_all and p.sizes["time"] == n_all
    err = np.linalg.norm(acc.values - rec_nm) / np.linalg.norm(rec_nm)
    # Newmark at 2 ms (period error (ωΔt)²/12) and the two reduced models: measured 0.41 %
    assert err < 0.01, err
    # the tail too: the free vibration after the record
    tail = slice(n_t, None)
    # (measured 2.8 %: the small late ringing, where the period error has accumulated)
    assert np.linalg.norm(acc.values[:, tail] - rec_nm[:, tail]) < 0.05 * np.linalg.norm(rec_nm[:, tail])
