"""The slab-in-site coupling: floating slabs on their steel springs on the flexible invert.

Two couplings of the track model to the site are available (``site.coupling``):

* ``spring_forces`` (default): the track model carries the slabs on their
  springs over a rigid base; the steel-spring forces it computes, p₀, are
  applied to the invert of the site.
* ``slab_in_site`` (the seed paper's): the fastener forces f_f of the track
  model are applied to slabs that stand on their springs on the site's
  flexible invert.

The second is obtained from the first by exact linear substructuring in the
frequency domain. With, for one slab, the mass-normalised plate modes η, the
free-plate modal dynamic stiffness D₀(ω) = Ω² − ω² + iω 2ζΩ, the mode shapes at
the fasteners Ψ_f and at the springs Ψ_s, the springs' dynamic stiffness
K_s = (k + iωc) I and the invert receptance at the spring points
H(ω) = L_sᵀ A(ω)⁻¹ L_s, the spring forces on the invert are

    p = (I + K_s (G₀ + H))⁻¹ K_s Ψ_s D₀⁻¹ Ψ_fᵀ f_f,     G₀ = Ψ_s D₀⁻¹ Ψ_sᵀ     (1)

(:func:`substructure_spring_forces`). With H = 0 this is the rigid-base spring
force p₀ = K_s Ψ_s D⁻¹ Ψ_fᵀ f_f, D = D₀ + Ψ_sᵀ K_s Ψ_s the slab on its springs
(the track model's). Eliminating the fastener forces with p₀,

    p = (I + T H)⁻¹ p₀,     T(ω) = K_s − K_s Ψ_s D⁻¹ Ψ_sᵀ K_s                   (2)

where T is the dynamic stiffness of the slab on its springs seen from its
base (the force on a blocked base per unit base displacement;
:func:`base_stiffness`). (1) and (2) are the same linear map (push-through
identity; checked in the tests); (2) is what the pipeline uses: it needs only
the spring forces the track stage already records for whole slabs, D (unlike
D₀) is regular at ω → 0 (the springs hold the rigid-body modes), and T is
block-diagonal over slabs, so one small complex solve per frequency couples all
slabs on the site. Springs outside the site model stand on rigid ground
(H = 0 there): only the rows and columns of T for the springs inside the model
enter (2).

H comes from a second reduced model of the site whose Krylov block is the
support loads (:func:`support_model`; cached beside the default reduced model
under its own file name, never changing the default model or its key). The
receivers then follow from p through the default reduced model, exactly as
for the default coupling.

The interaction is applied over the band the support model was reduced for
(``frequency_range_hz``); above it H is taken as 0 (p = p₀; the slab isolates
there and T H is small — its size at the top of the band is reported in the
attributes).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

COUPLINGS = ("spring_forces", "slab_in_site")


# --------------------------------------------------------------------------
# one slab


def spring_dynamic_stiffness(slab, omega) -> np.ndarray:
    """k + iωc of one steel spring [N/m] at angular frequencies ``omega``."""
    w = np.asarray(omega, dtype=float)
    return slab.spring_stiffness_n_m + 1j * w * slab.spring_damping_n_s_m


def slab_dynamic_stiffness(slab, omega: float, *, on_springs: bool = True) -> np.ndarray:
    """Modal dynamic stiffness of one slab (unit modal masses): on its springs over a rigid base, or free.

    Returns
    -------
    numpy.ndarray
        (n_modes, n_modes) complex: K + iωC − ω²I, with K, C those of
        :class:`~fstopt.track.slab.SlabModes` (springs included) or, for
        ``on_springs=False``, of the free plate (springs' Ψ_sᵀ k Ψ_s, Ψ_sᵀ c Ψ_s removed).
    """
    K, C = slab.stiffness, slab.damping
    if not on_springs:
        psi = slab.spring_shapes
        K = K - slab.spring_stiffness_n_m * psi.T @ psi
        C = C - slab.spring_damping_n_s_m * psi.T @ psi
    n = K.shape[0]
    return K + 1j * omega * C - omega * omega * np.eye(n)


def base_stiffness(slab, frequencies_hz, springs=None) -> np.ndarray:
    """T(ω) = K_s − K_s Ψ_s D(ω)⁻¹ Ψ_sᵀ K_s of one slab on its springs, seen from its base.

    Parameters
    ----------
    slab
        :class:`~fstopt.track.slab.SlabModes`.
    frequencies_hz
        (n_f,) frequencies [Hz].
    springs
        Indices of the slab's springs (rows of ``slab.springs``) to keep; default all.

    Returns
    -------
    numpy.ndarray
        (n_f, n, n) complex [N/m]: the force on the base at spring i per unit base
        displacement at spring j, the slab free to move on all its springs.
    """
    psi = slab.spring_shapes
    sel = np.arange(psi.shape[0]) if springs is None else np.asarray(springs)
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    out = np.empty((freqs.size, sel.size, sel.size), dtype=np.complex128)
    ps = psi[sel]
    for i, f in enumerate(freqs):
        w = 2.0 * np.pi * f
        ks = spring_dynamic_stiffness(slab, w)
        D = slab_dynamic_stiffness(slab, w)
        G = ps @ np.linalg.solve(D, ps.T)
        out[i] = ks * np.eye(sel.size) - ks * ks * G
    return out


def substructure_spring_forces(slab, fastener_shapes, receptance, fastener_forces, frequencies_hz) -> np.ndarray:
    """Spring forces on a flexible base from fastener forces on one slab, eq. (1) of the module notes.

    Parameters
    ----------
    slab
        :class:`~fstopt.track.slab.SlabModes`.
    fastener_shapes
        (n_fasteners, n_modes) Ψ_f: the slab's mode shapes at the fasteners loading it.
    receptance
        (n_f, n_springs, n_springs) H(ω) of the base at the slab's springs [m/N]
        (downward displacement per downward force; zero rows and columns for
        springs on rigid ground), or None for a rigid base.
    fastener_forces
        (n_fasteners, n_f) complex amplitudes [N], positive pressing the slab down.
    frequencies_hz
        (n_f,) frequencies [Hz], all > 0.

    Returns
    -------
    numpy.ndarray
        (n_springs, n_f) complex spring forces on the base [N], positive downward.
    """
    psi_s = slab.spring_shapes
    psi_f = np.asarray(fastener_shapes)
    F = np.asarray(fastener_forces, dtype=np.complex128)
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    n_s = psi_s.shape[0]
    out = np.empty((n_s, freqs.size), dtype=np.complex128)
    for i, f in enumerate(freqs):
        w = 2.0 * np.pi * f
        ks = spring_dynamic_stiffness(slab, w)
        D0 = slab_dynamic_stiffness(slab, w, on_springs=False)
        G0 = psi_s @ np.linalg.solve(D0, psi_s.T)
        rhs = ks * (psi_s @ np.linalg.solve(D0, psi_f.T @ F[:, i]))
        B = G0 if receptance is None else G0 + receptance[i]
        out[:, i] = np.linalg.solve(np.eye(n_s) + ks * B, rhs)
    return out


def interaction_forces(T, H, p0) -> np.ndarray:
    """p = (I + T H)⁻¹ p₀ frequency by frequency, eq. (2) of the module notes.

    Parameters
    ----------
    T, H
        (n_f, n, n) base stiffness of the slabs (block-diagonal over slabs) and
        receptance of the base at the same springs.
    p0
        (n, n_f) rigid-base spring forces.

    Returns
    -------
    numpy.ndarray
        (n, n_f) spring forces on the flexible base.
    """
    n = p0.shape[0]
    B = np.eye(n)[None] + T @ H
    return np.linalg.solve(B, np.asarray(p0, dtype=np.complex128).T[..., None])[..., 0].T


# --------------------------------------------------------------------------
# on the site


def site_base_stiffness(model, slab, frequencies_hz, *, line: int = 0) -> np.ndarray:
    """T(ω) of every slab of ``line`` on the site, block-diagonal, in the order of its support columns.

    A slab's springs outside the model stand on rigid ground: only the rows and
    columns of its springs inside the model are kept.

    Returns
    -------
    numpy.ndarray
        (n_f, n_sup, n_sup) complex [N/m], n_sup = the line's support count.
    """
    cols = model.support_columns(line)
    sup = model.support_points.iloc[cols]
    index = {(int(a), int(b)): i for i, (a, b) in enumerate(zip(slab.springs["section"], slab.springs["side"]))}
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    out = np.zeros((freqs.size, cols.size, cols.size), dtype=np.complex128)
    pos = np.arange(cols.size)
    for s in np.unique(sup["slab"].to_numpy()):
        here = pos[sup["slab"].to_numpy() == s]
        rows = [index[(int(a), int(b))] for a, b in zip(sup["section"].to_numpy()[here], sup["side"].to_numpy()[here])]
        out[:, here[:, None], here[None, :]] = base_stiffness(slab, freqs, rows)
    return out


def support_model(model, *, line: int = 0, progress: bool = False):
    """The reduced model of the site with the support loads of ``line`` as its Krylov block.

    Its outputs and inputs are both the line's unit support loads, so
    ``displacement(f)`` is the invert receptance at the springs H(ω)
    (n_sup, n_sup, n_f) [m/N]. Built once and cached beside the default reduced
    model (``site-<hash>-supports-line<k>.npz``); the default reduced model and its
    key are not touched. The site's reduction settings are used; the greedy
    check compares H against direct solves.
    """
    key = int(line)
    store = model.__dict__.setdefault("_support_models", {})
    if key in store:
        return store[key]
    from .cache import load_reduced, save_reduced
    from .reduction import reduce_matrices, reduction_range_hz

    suffix = f"supports-line{key}"
    red = load_reduced(model, suffix=suffix)
    if red is None:
        cols = model.support_columns(line)
        S = model.support_loads[:, cols]
        s = model.site.reduction
        m = model.matrices
        if progress:
            print(f"site {model.site_hash}: reducing for the {cols.size} supports of line {key}", flush=True)
        red = reduce_matrices(m.stiffness, m.mass, m.damping, S, S, reduction_range_hz(model.site), moments=s.moments,
                              initial_points=s.initial_points, max_points=s.max_points, tolerance=s.tolerance,
                              keep_basis=False, progress=progress)
        save_reduced(model, red, suffix=suffix, with_basis=False)
    elif progress:
        print(f"site {model.site_hash}: support model of line {key} read from the cache ({red.size} unknowns)")
    store[key] = red
    return red


def support_receptance(model, frequencies_hz, *, line: int = 0, method: str = "reduced") -> np.ndarray:
    """H(ω) = L_sᵀ A(ω)⁻¹ L_s at the supports of ``line``: (n_f, n_sup, n_sup) [m/N].

    ``method="reduced"`` evaluates the support model; ``"direct"`` factorises
    the full site at every frequency (the reference).
    """
    freqs = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if method == "reduced":
        return np.moveaxis(support_model(model, line=line).displacement(freqs), -1, 0)
    if method != "direct":
        raise ValueError(f"unknown method {method!r}; use 'reduced' or 'direct'")
    from .solvers import factorize

    S = model.support_loads[:, model.support_columns(line)]
    Sd = S.toarray().astype(np.complex128)
    out = []
    for f in freqs:
        fac = factorize(model.dynamic_matrix(f))
        try:
            out.append(np.asarray(S.T @ fac.solve(Sd)))
        finally:
            fac.release()
    return np.stack(out)


def coupled_support_forces(model, slab, support_forces: xr.DataArray, *, line: int = 0, tail_s: float = 2.0,
                           method: str = "reduced", chunk: int = 256) -> xr.DataArray:
    """Spring forces on the flexible invert from the rigid-base spring forces, eq. (2), in the time domain.

    Parameters
    ----------
    model
        A built :class:`~fstopt.site.model.SiteModel`.
    slab
        :class:`~fstopt.track.slab.SlabModes` of the track's slabs.
    support_forces
        Rigid-base spring forces p₀ [N], positive downward, labelled as for
        :func:`fstopt.site.receiver_response` with the site's slab numbers,
        starting at zero.
    line
        The line the forces act on; its slabs stand on the invert.
    tail_s
        Zero padding against wrap-around of the convolution.
    method
        Receptance from the support model ("reduced") or by direct solves ("direct", slow).

    Returns
    -------
    xarray.DataArray
        (support, time) with slab, section, side, x_m, y_m coordinates (the
        line's supports inside the site), the zero-padded length included. Attrs:
        the band of the interaction and max |T H| at its top.
    """
    from scipy import fft as sfft

    from .response import support_spectra

    dt, cols, sup, dropped, _, n, bins, Pw = support_spectra(model, support_forces, line=line, tail_s=tail_s)
    if method == "reduced":
        lo, hi = support_model(model, line=line).frequency_range_hz
    else:
        hi = float(bins[-1])
    # The zero-frequency bin included: the static interaction is not the identity (a uniform
    # settlement of the invert moves the slab with it), and leaving it out would offset p by a
    # constant over the whole padded record.
    use = np.flatnonzero(bins <= hi * (1 + 1e-12))
    top = 0.0
    for start in range(0, use.size, chunk):
        idx = use[start:start + chunk]
        f = bins[idx]
        T = site_base_stiffness(model, slab, f, line=line)
        H = support_receptance(model, f, line=line, method=method)
        Pw[:, idx] = interaction_forces(T, H, Pw[:, idx])
        if start + chunk >= use.size:
            top = float(np.abs(T[-1] @ H[-1]).max())
    p = sfft.irfft(Pw, n=n, axis=1)
    t0 = float(support_forces["time"].values[0])
    return xr.DataArray(
        p, dims=("support", "time"),
        coords={"support": np.arange(cols.size), "time": t0 + dt * np.arange(n),
                **{k: ("support", sup[k].to_numpy()) for k in ("slab", "section", "side", "x_m", "y_m")}},
        name="spring_force",
        attrs={"units": "N", "coupling": "slab_in_site",
               "description": "steel-spring force on the flexible invert (+z downward)",
               "interaction_up_to_hz": float(bins[use[-1]]) if use.size else 0.0,
               "max_abs_TH_at_top": top, "forces_dropped_outside_site": int(dropped)},
    )


def slab_in_site_response(model, slab, support_forces: xr.DataArray, *, line: int = 0, tail_s: float = 2.0,
                          keep_tail: bool = False, method: str = "reduced"):
    """Receiver accelerations with the slabs on the flexible invert (the seed's coupling).

    The rigid-base spring forces are turned into the forces on the flexible
    invert (:func:`coupled_support_forces`), then convolved with the site's
    default reduced model (:func:`fstopt.site.reduced_response`).

    Returns
    -------
    (accelerations, spring_forces)
        (receiver, time) [m/s²] and the coupled invert spring forces (support, time) [N].
    """
    from .response import reduced_response

    n_t = support_forces.sizes["time"]
    p = coupled_support_forces(model, slab, support_forces, line=line, tail_s=tail_s, method=method)
    a = reduced_response(model, p, line=line, tail_s=tail_s, keep_tail=True)
    # With the tail: the padded length of the record, as reduced_response(keep_tail=True) gives for p₀.
    a = a.isel(time=slice(0, p.sizes["time"] if keep_tail else n_t))
    a.attrs.update(coupling="slab_in_site", interaction_up_to_hz=p.attrs["interaction_up_to_hz"],
                   max_abs_TH_at_top=p.attrs["max_abs_TH_at_top"])
    return a, p
