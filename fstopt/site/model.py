"""The site finite-element model: mesh, matrices, boundaries, supports, receivers.

:func:`build_site` turns a :class:`~fstopt.config.site.Site` and the track it
carries into a :class:`SiteModel`. Axes are the project's throughout (x along
the track, y to the right, z downward): the mesh is generated in those axes,
so a downward support force is +z in the model as well as in the track model.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import pandas as pd
import scipy.sparse as sp

from .assembly import Matrices
from .domain import constrained_dofs, domain_matrices
from .geometry import MEMBERS, SiteGeometry, boundary_spec, site_geometry
from .mesh import BoxMesh
from .sizing import bending_frequency, column_kappa, plate_kappa, shear_wave_frequency

COMPONENT = {"x": 0, "y": 1, "z": 2}


@dataclass
class SiteModel:
    """A built site: everything the transfer functions and the time-domain check need.

    Attributes
    ----------
    site
        The validated site inputs.
    geometry
        Grid lines, materials and members (:class:`~fstopt.site.geometry.SiteGeometry`).
    mesh
        The hexahedral mesh (:class:`~fstopt.site.mesh.BoxMesh`).
    free_dofs
        Indices of the unconstrained dofs; matrices and vectors below are on these.
    support_points
        One row per steel spring loaded in the model: line, slab, section, side,
        x_m, y_m (site coordinates), z_m (invert top), the element whose face
        carries its consistent nodal load, and the nearest node of it.
    receivers
        One row per receiver: name, point, floor, x_m, y_m, z_m, direction.
    validity
        Per material and member: element count, largest element, wave type and
        the highest frequency resolved in the near and far field.
    valid_up_to_hz
        The lowest near-field validity over all materials: transfer functions
        above it are not resolved.
    track
        The :class:`~fstopt.config.track.Track` the site carries (its slabs stand
        on the invert in the ``slab_in_site`` coupling).
    """

    site: object
    track_layout: pd.DataFrame
    geometry: SiteGeometry
    mesh: BoxMesh
    free_dofs: np.ndarray
    support_points: pd.DataFrame
    receivers: pd.DataFrame
    support_loads: sp.csr_matrix = field(repr=False)
    receiver_loads: sp.csr_matrix = field(repr=False)
    validity: pd.DataFrame = field(repr=False)
    valid_up_to_hz: float = 0.0
    site_hash: str = ""
    timings_s: dict = field(default_factory=dict)
    track: object = field(default=None, repr=False)
    _reduced: object = field(default=None, repr=False)
    _cache_dir: object = field(default=None, repr=False)

    @property
    def n_dofs(self) -> int:
        """Unconstrained unknowns."""
        return int(self.free_dofs.size)

    @cached_property
    def matrices(self) -> Matrices:
        """K, M and C on the free dofs (assembled on first use)."""
        t0 = time.perf_counter()
        full = _assemble_full(self)
        f = self.free_dofs
        out = Matrices(*(m[f][:, f].tocsr() for m in (full.stiffness, full.mass, full.damping)))
        self.timings_s["assembly"] = time.perf_counter() - t0
        return out

    @property
    def stiffness(self) -> sp.csr_matrix:
        return self.matrices.stiffness

    @property
    def mass(self) -> sp.csr_matrix:
        return self.matrices.mass

    @property
    def damping(self) -> sp.csr_matrix:
        return self.matrices.damping

    def dynamic_matrix(self, frequency_hz: float) -> sp.csr_matrix:
        """K + iωC − ω²M at ``frequency_hz`` (complex symmetric)."""
        w = 2.0 * np.pi * frequency_hz
        m = self.matrices
        return (m.stiffness - w * w * m.mass + 1j * w * m.damping).tocsr()

    def support_columns(self, line: int | None = None) -> np.ndarray:
        """Column indices of ``support_loads`` for one line (all lines if None)."""
        if line is None:
            return np.arange(len(self.support_points))
        lines = sorted(self.support_points["line"].unique())
        if line not in lines:
            raise ValueError(f"line {line} has no supports in this site; lines: {lines}")
        return np.flatnonzero(self.support_points["line"].to_numpy() == line)

    @property
    def reduced(self):
        """The reduced model (built, or read from the cache, on first use)."""
        if self._reduced is None:
            from .reduction import reduce_site

            self._reduced = reduce_site(self, progress=False)
        return self._reduced

    def full_vector(self, free_values: np.ndarray) -> np.ndarray:
        """A field on free dofs expanded to every dof of the mesh (0 at fixed dofs)."""
        out = np.zeros((self.mesh.n_dofs,) + free_values.shape[1:], dtype=free_values.dtype)
        out[self.free_dofs] = free_values
        return out

    def summary(self) -> dict:
        """Headline numbers of the model, units in the keys."""
        return {
            "site_hash": self.site_hash,
            "elements": int(self.mesh.n_elements),
            "nodes": int(self.mesh.n_nodes),
            "unknowns": self.n_dofs,
            "supports": int(len(self.support_points)),
            "receivers": int(len(self.receivers)),
            "valid_up_to_Hz": float(self.valid_up_to_hz),
        }

    def export_vtk(self, path, **kwargs):
        """Write the mesh with materials (and optional fields) to a VTK file; see :func:`fstopt.site.export.export_vtk`."""
        from .export import export_vtk

        return export_vtk(self, path, **kwargs)

    def plot_mesh(self, **kwargs):
        """Cross-sections of the mesh coloured by member; see :func:`fstopt.plots.site.plot_mesh`."""
        from ..plots.site import plot_mesh

        return plot_mesh(self, **kwargs)

    def plot_validity(self):
        """Resolved frequency per material and member; see :func:`fstopt.plots.site.plot_validity`."""
        from ..plots.site import plot_validity

        return plot_validity(self)

    @staticmethod
    def plot_transfer(transfer, **kwargs):
        """|accelerance| against frequency; see :func:`fstopt.plots.site.plot_transfer`."""
        from ..plots.site import plot_transfer

        return plot_transfer(transfer, **kwargs)


# --------------------------------------------------------------------------
# supports and receivers


def track_support_layout(site, track) -> pd.DataFrame:
    """Steel springs of every line in site coordinates (before clipping to the model).

    Uses :func:`fstopt.track.layout.spring_layout` with the slab and bearing of
    ``track``; x is shifted by ``site.supports.track_origin_x`` and y by each
    line's centre (the middle of its tunnel cell).
    """
    from ..config.errors import InputError
    from ..track.layout import spring_layout

    if track.slab is None or track.support != "floating_slab":
        raise InputError(
            "the site model couples to the track at the steel springs of floating slabs; this track has "
            f"support {track.support!r} without slabs (coupling at fasteners is not built)"
        )
    slab = track.slab
    # The spread of the springs across the slab is the track's; 1.5 m if an older track input lacks it.
    semi = getattr(slab.bearing, "lateral_semi_span", None) or 1.5
    base = spring_layout(site.supports.n_slabs, slab.length, slab.bearing.spacing, slab.bearing.per_section, semi)
    frames = []
    for line, yc in enumerate(site.tunnel.line_centres_y()):
        df = base.copy()
        df.insert(0, "line", line)
        df["x_m"] = df["x_m"] + site.supports.track_origin_x
        df["y_m"] = df["y_m"] + yc
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def _support_points(layout: pd.DataFrame, geom: SiteGeometry, site) -> pd.DataFrame:
    (x0, x1), _, _ = geom.interior
    keep = (layout["x_m"] > x0 + 1e-9) & (layout["x_m"] < x1 - 1e-9)
    out = layout[keep].reset_index(drop=True).copy()
    if out.empty:
        from ..config.errors import InputError

        raise InputError(
            f"no steel spring lies inside the model (x {x0:g}..{x1:g} m); check site.supports.track_origin_x "
            "and n_slabs against the building position"
        )
    out["z_m"] = site.tunnel.invert_top
    return out


def _receiver_table(site, geom: SiteGeometry) -> pd.DataFrame:
    rows = []
    b = site.building
    if b is None:
        return pd.DataFrame(columns=["name", "point", "floor", "x_m", "y_m", "z_m", "direction"])
    tops = geom.floor_top_z_m
    for r in site.receivers:
        floors = range(1, b.storeys + 1) if r.floors == "all" else r.floors
        for fl in floors:
            for d in r.directions:
                rows.append({
                    "name": f"{r.name}-F{fl}-{d}", "point": r.name, "floor": int(fl),
                    "x_m": float(r.x), "y_m": float(r.y), "z_m": float(tops[fl - 1]), "direction": d,
                })
    return pd.DataFrame(rows, columns=["name", "point", "floor", "x_m", "y_m", "z_m", "direction"])


# --------------------------------------------------------------------------
# element properties and boundaries


def _source_distance(points: np.ndarray, supports: pd.DataFrame) -> np.ndarray:
    """Distance from points to the loaded track segments (one per line, at invert level)."""
    best = np.full(len(points), np.inf)
    for _, grp in supports.groupby("line"):
        xa, xb = grp["x_m"].min(), grp["x_m"].max()
        y = grp["y_m"].mean()
        z = grp["z_m"].iloc[0]
        dx = np.maximum(0.0, np.maximum(xa - points[:, 0], points[:, 0] - xb))
        d = np.sqrt(dx**2 + (points[:, 1] - y) ** 2 + (points[:, 2] - z) ** 2)
        best = np.minimum(best, d)
    return best


def _assemble_full(model: SiteModel) -> Matrices:
    spec = boundary_spec(model.site)
    return domain_matrices(model.mesh, model.geometry.materials, model.site.rayleigh_range_hz, spec,
                           lambda pts: _source_distance(pts, model.support_points))


# --------------------------------------------------------------------------
# validity


def validity_table(geom: SiteGeometry, mesh: BoxMesh, site) -> pd.DataFrame:
    """Highest frequency each material and member resolves, near field and far field."""
    n_e = site.elements_per_wavelength
    em = mesh.element_material
    mem = geom.cell_member[tuple(mesh.element_cell.T)]
    h = mesh.element_size_m
    centre = mesh.element_centre_m
    (nx0, nx1), (ny0, ny1) = geom.near
    near = (centre[:, 0] >= nx0) & (centre[:, 0] <= nx1) & (centre[:, 1] >= ny0) & (centre[:, 1] <= ny1)
    rows = []
    b = site.building
    t = site.tunnel
    for mi, mat in enumerate(geom.materials):
        for code, member in enumerate(MEMBERS):
            sel = (em == mi) & (mem == code)
            if not sel.any():
                continue
            hs = h[sel]
            if member == "soil":
                size = hs.max(axis=1)
                freq = shear_wave_frequency(mat.shear_wave_speed, size, n_e)
                wave = "shear"
            else:
                if member == "slab":
                    kap = plate_kappa(mat.youngs_modulus, mat.poisson_ratio, mat.density, b.slab_thickness)
                    size = np.maximum(hs[:, 0], hs[:, 1])
                elif member == "raft":
                    kap = plate_kappa(mat.youngs_modulus, mat.poisson_ratio, mat.density, b.raft_thickness)
                    size = np.maximum(hs[:, 0], hs[:, 1])
                elif member == "column":
                    kap = column_kappa(mat.youngs_modulus, mat.density, b.column_size)
                    size = hs[:, 2]
                elif member == "wall":
                    thin = min(w.thickness for w in b.walls)
                    kap = plate_kappa(mat.youngs_modulus, mat.poisson_ratio, mat.density, thin)
                    size = np.sort(hs, axis=1)[:, 1:].max(axis=1)
                else:  # tunnel members: the two larger edges span the member
                    thin = min(t.wall_thickness, t.middle_wall_thickness, t.roof_thickness, t.invert_thickness)
                    kap = plate_kappa(mat.youngs_modulus, mat.poisson_ratio, mat.density, thin)
                    size = np.sort(hs, axis=1)[:, 1:].max(axis=1)
                freq = bending_frequency(kap, size, n_e)
                wave = "bending"
            nsel = near[sel]
            rows.append({
                "material": mat.name, "member": member, "elements": int(sel.sum()), "wave": wave,
                "largest_element_m": float(size.max()),
                "near_field_hz": float(freq[nsel].min()) if nsel.any() else np.nan,
                "far_field_hz": float(freq[~nsel].min()) if (~nsel).any() else np.nan,
            })
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------


def site_hash(site, layout: pd.DataFrame) -> str:
    """Identity of a built site: resolved inputs, the track layout it carries, the fstopt version."""
    import hashlib
    import json

    from .. import __version__

    payload = json.dumps(
        {
            # The coupling chooses how forces reach the site, not the site: it is left out.
            "site": site.model_dump(mode="json", exclude={"coupling"}),
            "layout": np.round(layout[["line", "slab", "section", "side", "x_m", "y_m"]].to_numpy(float), 9).tolist(),
            "version": __version__,
            "model": 1,
        },
        sort_keys=True,
    )
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def build_site(site, track, *, cache_dir=None, progress: bool = True, reduce: bool = True) -> SiteModel:
    """Build the site model of ``site`` carrying ``track``, with its reduced model.

    Parameters
    ----------
    site
        A :class:`fstopt.config.site.Site` (validated).
    track
        The :class:`fstopt.config.track.Track` whose steel springs load the invert.
    cache_dir
        Folder of the reduced-model cache (default ``$FSTOPT_CACHE`` or
        ``.fstopt-cache`` in the working directory).
    progress
        Print progress of the expensive steps.
    reduce
        Build (or read from the cache) the reduced model now, so that later
        evaluations and other processes find it ready.

    Returns
    -------
    SiteModel
    """
    t0 = time.perf_counter()
    layout = track_support_layout(site, track)
    source_x = (float(layout["x_m"].min()), float(layout["x_m"].max()))
    geom = site_geometry(site, source_x)
    mesh = BoxMesh(geom.x_m, geom.y_m, geom.z_m, geom.cell_material, kind=site.mesh.element)
    supports = _support_points(layout, geom, site)
    receivers = _receiver_table(site, geom)
    fixed_dofs = constrained_dofs(mesh, boundary_spec(site), below_z=0.0)
    free = np.setdiff1d(np.arange(mesh.n_dofs), fixed_dofs)
    i_tunnel = next(i for i, m in enumerate(geom.materials) if m.name == "tunnel concrete")
    pts = supports[["x_m", "y_m", "z_m"]].to_numpy()
    S = mesh.interpolation(pts, np.full(len(pts), COMPONENT["z"]), materials=[i_tunnel])
    elems, _ = mesh.locate(pts, materials=[i_tunnel])
    supports["element"] = elems
    # The load is the consistent nodal load of the element face under the spring; "node" is
    # the nearest node of that element, for reference.
    en = mesh.element_nodes[elems]
    d = np.linalg.norm(mesh.nodes_m[en] - pts[:, None, :], axis=2)
    supports["node"] = en[np.arange(len(pts)), np.argmin(d, axis=1)]
    if len(receivers):
        i_b = next(i for i, m in enumerate(geom.materials) if m.name == "building concrete")
        rp = receivers[["x_m", "y_m", "z_m"]].to_numpy()
        Rr = mesh.interpolation(rp, receivers["direction"].map(COMPONENT).to_numpy(), materials=[i_b])
    else:
        Rr = sp.csr_matrix((0, mesh.n_dofs))
    validity = validity_table(geom, mesh, site)
    valid = float(np.nanmin(validity["near_field_hz"].to_numpy()))
    model = SiteModel(
        site=site, track_layout=layout, geometry=geom, mesh=mesh, free_dofs=free, support_points=supports,
        receivers=receivers, support_loads=S[:, free].T.tocsc(), receiver_loads=Rr[:, free].T.tocsc(),
        validity=validity, valid_up_to_hz=valid, site_hash=site_hash(site, layout), track=track,
        _cache_dir=cache_dir,
    )
    model.timings_s["mesh"] = time.perf_counter() - t0
    if progress:
        print(f"site {model.site_hash}: {mesh.n_elements} elements, {model.n_dofs} unknowns, "
              f"{len(supports)} supports, {len(receivers)} receivers, valid up to {valid:.1f} Hz")
    if reduce and len(receivers):
        from .reduction import reduce_site

        model._reduced = reduce_site(model, progress=progress)
    return model
