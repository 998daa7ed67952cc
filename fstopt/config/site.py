"""Site inputs: layered soil, tunnel, building, mesh, boundaries, damping, receivers.

Coordinates are the project's: x along the track (direction of travel), y
lateral positive to the right, z positive downward, z = 0 at the ground
surface. Building floors therefore sit at negative z.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, field_validator, model_serializer, model_validator

from .base import FstModel, PresetModel
from .units import DampingRatio, Density, Distance, Frequency, Length, Modulus, quantity

# Poisson's ratio without the generic bounds, so that the message can say why.
_Poisson = quantity("1")


def _check_poisson(value: float) -> float:
    if value >= 0.5:
        raise ValueError(
            f"Poisson's ratio {value:g} must be below 0.5: 0.5 is an incompressible material, which a "
            "displacement finite-element model cannot represent (water-saturated soil: use the drained "
            "skeleton's ratio, at most about 0.49)"
        )
    if value <= -1.0:
        raise ValueError(f"Poisson's ratio {value:g} must be above -1")
    return value


class SoilLayer(FstModel):
    """A horizontal soil layer, from the ground surface down."""

    thickness: Length
    density: Density
    youngs_modulus: Modulus
    poisson_ratio: _Poisson
    damping_ratio: DampingRatio

    @field_validator("density")
    @classmethod
    def _plausible_soil_density(cls, value: float) -> float:
        if not 1000.0 <= value <= 3000.0:
            raise ValueError(
                f"soil density {value:g} kg/m³ is outside 1000-3000 kg/m³; no soil or rock is "
                "that dense (a misprint such as 12,150 for 2150?)"
            )
        return value

    @field_validator("poisson_ratio")
    @classmethod
    def _poisson(cls, value: float) -> float:
        return _check_poisson(value)

    @property
    def shear_modulus(self) -> float:
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def shear_wave_speed(self) -> float:
        return math.sqrt(self.shear_modulus / self.density)


class Soil(PresetModel):
    """Horizontally layered soil; the last layer continues to any depth."""

    presets = {
        "seed_table3": {
            "layers": [
                {"thickness": 2.0, "density": 1750.0, "youngs_modulus": 85e6, "poisson_ratio": 0.404, "damping_ratio": 0.05},
                {"thickness": 7.5, "density": 2000.0, "youngs_modulus": 96e6, "poisson_ratio": 0.395, "damping_ratio": 0.05},
                {"thickness": 3.8, "density": 2150.0, "youngs_modulus": 1271e6, "poisson_ratio": 0.311, "damping_ratio": 0.05},
                {"thickness": 48.4, "density": 2500.0, "youngs_modulus": 5096e6, "poisson_ratio": 0.295, "damping_ratio": 0.05},
            ]
        }
    }
    preset_sources = {
        "seed_table3": "Seed paper Table 3. Layer 3 density printed as 12.15e3 kg/m³, an evident "
        "misprint: 2150 kg/m³ is used here."
    }

    layers: list[SoilLayer] = Field(min_length=1)

    def interfaces(self) -> list[float]:
        """Depths of the layer bottoms [m] (the last one is nominal: that layer continues)."""
        out, z = [], 0.0
        for layer in self.layers:
            z += layer.thickness
            out.append(z)
        return out


class Concrete(PresetModel):
    """Reinforced concrete of the tunnel and the building (linear elastic, Rayleigh damping)."""

    presets = {
        "c35": {"youngs_modulus": 3.15e10, "poisson_ratio": 0.2, "density": 2500.0, "damping_ratio": 0.05},
        "c40": {"youngs_modulus": 3.25e10, "poisson_ratio": 0.2, "density": 2500.0, "damping_ratio": 0.05},
    }
    preset_sources = {
        "c35": "GB 50010-2010 Table 4.1.5 (E_c = 3.15e4 N/mm² for C35) and 4.1.8 (ν = 0.2); reinforced "
        "concrete 25 kN/m³ (GB 50009); damping ratio 0.05 as GB 50011 uses for concrete structures.",
        "c40": "GB 50010-2010 Table 4.1.5 (E_c = 3.25e4 N/mm² for C40), ν = 0.2, 2500 kg/m³, ξ = 0.05.",
    }

    youngs_modulus: Modulus
    poisson_ratio: _Poisson
    density: Density
    damping_ratio: DampingRatio

    @field_validator("poisson_ratio")
    @classmethod
    def _poisson(cls, value: float) -> float:
        return _check_poisson(value)

    @field_validator("density")
    @classmethod
    def _plausible_concrete(cls, value: float) -> float:
        if not 1500.0 <= value <= 3500.0:
            raise ValueError(f"concrete density {value:g} kg/m³ is outside 1500-3500 kg/m³")
        return value


class Tunnel(FstModel):
    """A cut-and-cover box tunnel along x with one or more cells side by side (left to right in y)."""

    cell_widths: list[Length] = Field(default_factory=lambda: [5.0, 5.0], min_length=1)
    cell_height: Length = 6.2
    wall_thickness: Length = 0.7
    middle_wall_thickness: Length = 0.7
    roof_thickness: Length = 0.8
    invert_thickness: Length = 1.0
    cover_depth: quantity("m", ge=0) = 0.0
    centre_y: Distance = 0.0
    track_cells: list[int] | None = Field(
        None, description="cells that carry a track line, left to right (default: every cell)"
    )
    material: Concrete = Field(default_factory=lambda: Concrete(preset="c35"))

    @property
    def outer_width(self) -> float:
        n = len(self.cell_widths)
        return sum(self.cell_widths) + 2 * self.wall_thickness + (n - 1) * self.middle_wall_thickness

    @property
    def invert_bottom(self) -> float:
        return self.cover_depth + self.roof_thickness + self.cell_height + self.invert_thickness

    @property
    def invert_top(self) -> float:
        return self.cover_depth + self.roof_thickness + self.cell_height

    def cell_bounds_y(self) -> list[tuple[float, float]]:
        """(left, right) inner faces of each cell [m]."""
        y = self.centre_y - 0.5 * self.outer_width + self.wall_thickness
        out = []
        for i, w in enumerate(self.cell_widths):
            out.append((y, y + w))
            y += w + self.middle_wall_thickness
        return out

    def line_centres_y(self) -> list[float]:
        """Track centre line y [m] of each line (line 0 is the leftmost track cell)."""
        cells = self.cell_bounds_y()
        idx = range(len(cells)) if self.track_cells is None else self.track_cells
        return [0.5 * (cells[i][0] + cells[i][1]) for i in idx]

    @model_validator(mode="after")
    def _cells(self):
        if self.track_cells is not None:
            n = len(self.cell_widths)
            bad = [i for i in self.track_cells if not 0 <= i < n]
            if bad:
                raise ValueError(f"track_cells {bad} do not exist: the tunnel has cells 0..{n - 1}")
            if not self.track_cells:
                raise ValueError("track_cells is empty: at least one cell must carry a track")
        return self


class Wall(FstModel):
    """A shear wall on a column line, over some bays, through some storeys."""

    along: Literal["x", "y"] = Field(description="direction the wall runs in")
    line: int = Field(ge=0, description="index of the column line it stands on (across its direction)")
    from_column: int = Field(ge=0)
    to_column: int = Field(ge=1)
    thickness: Length = 0.25

    @model_validator(mode="after")
    def _span(self):
        if self.to_column <= self.from_column:
            raise ValueError(f"to_column ({self.to_column}) must exceed from_column ({self.from_column})")
        return self


class Building(FstModel):
    """A reinforced-concrete flat-slab frame: columns on a grid, floor slabs, optional walls."""

    storeys: int = Field(6, ge=1, le=60)
    storey_height: Length = 3.6
    ground_storey_height: Length | None = None
    bays_x: list[Length] = Field(default_factory=lambda: [7.2, 7.2, 7.2, 7.2], min_length=1)
    bays_y: list[Length] = Field(default_factory=lambda: [5.7, 5.7, 5.7, 5.7], min_length=1)
    origin_x: Distance = 0.0
    centre_y: Distance = 0.0
    slab_thickness: Length = 0.2
    column_size: Length = 0.7
    walls: list[Wall] = Field(default_factory=list)
    foundation: Literal["integral", "raft"] = "integral"
    raft_thickness: Length = 0.8
    material: Concrete = Field(default_factory=lambda: Concrete(preset="c35"))

    def column_lines_x(self) -> list[float]:
        out = [self.origin_x]
        for b in self.bays_x:
            out.append(out[-1] + b)
        return out

    def column_lines_y(self) -> list[float]:
        width = sum(self.bays_y)
        out = [self.centre_y - 0.5 * width]
        for b in self.bays_y:
            out.append(out[-1] + b)
        return out

    def storey_heights(self) -> list[float]:
        first = self.ground_storey_height or self.storey_height
        return [first] + [self.storey_height] * (self.storeys - 1)

    def floor_top_z(self) -> list[float]:
        """z of the top of floor slab k = 1..storeys [m] (negative: above ground)."""
        out, z = [], 0.0
        for h in self.storey_heights():
            z -= h
            out.append(z)
        return out

    @property
    def footprint_x(self) -> tuple[float, float]:
        xs = self.column_lines_x()
        return xs[0] - 0.5 * self.column_size, xs[-1] + 0.5 * self.column_size

    @property
    def footprint_y(self) -> tuple[float, float]:
        ys = self.column_lines_y()
        return ys[0] - 0.5 * self.column_size, ys[-1] + 0.5 * self.column_size

    @model_validator(mode="after")
    def _geometry(self):
        if self.slab_thickness >= min(self.storey_heights()):
            raise ValueError("slab_thickness must be smaller than the storey height")
        nx, ny = len(self.bays_x) + 1, len(self.bays_y) + 1
        if self.column_size >= min(self.bays_x + self.bays_y):
            raise ValueError("column_size must be smaller than the smallest bay")
        for i, w in enumerate(self.walls):
            lines, cols = (ny, nx) if w.along == "x" else (nx, ny)
            if w.line >= lines or w.to_column >= cols:
                raise ValueError(
                    f"walls[{i}] runs along {w.along} on column line {w.line} from column {w.from_column} "
                    f"to {w.to_column}, but there are {lines} lines and {cols} columns on each"
                )
        return self


class Receiver(FstModel):
    """A named plan position on the floors; one receiver per floor and direction."""

    name: str = Field(min_length=1)
    x: Distance
    y: Distance
    floors: list[int] | Literal["all"] = "all"
    directions: list[Literal["x", "y", "z"]] = Field(default_factory=lambda: ["z", "x", "y"], min_length=1)


class Supports(FstModel):
    """Where the track's steel springs stand on the tunnel invert.

    Their spacing, count per section and lateral spread come from the track
    (``track.slab.bearing``), so that the site loads the points the track model
    computes forces at.
    """

    track_origin_x: Distance = Field(-10.0, description="site x of the track's x = 0 (start of slab 0)")
    n_slabs: int = Field(2, ge=1, description="slabs laid along the site from track_origin_x")


class MeshSettings(FstModel):
    """How the mesh is generated and graded.

    The default 2.5 quadratic (hex20) elements per wavelength keeps the shear-wave phase
    error below 2.4 % in every direction (3D Bloch analysis, docs/site.md); linear (hex8)
    elements at the classic λ/6 err by up to 8.2 %.
    """

    max_frequency: Frequency = Field(30.0, description="highest frequency the near field must resolve")
    element: Literal["hex20", "hex8"] = "hex20"
    elements_per_wavelength: float | None = Field(
        None, ge=2.0, description="elements per shortest wavelength (default: 2.5 for hex20, 6 for hex8)"
    )
    element_size: Length | None = Field(None, description="fixed largest element size [m] instead of the rule")
    end_margin: quantity("m", ge=0) = 6.0
    lateral_margin: quantity("m", ge=0) = 6.0
    depth: Length = 16.0
    near_field_margin: quantity("m", ge=0) = 2.0
    far_field_growth: float = Field(1.3, ge=1.0, le=2.0)
    far_field_frequency_ratio: float = Field(0.6, gt=0.0, le=1.0)
    feature_tolerance: Length = 0.05


class Boundary(FstModel):
    """Artificial boundaries on the sides and bottom of the soil box."""

    kind: Literal["viscous_spring", "viscous_spring_surface", "lysmer", "fixed", "free"] = "viscous_spring"
    alpha_n: float = Field(4.0 / 3.0, ge=0.0, description="normal spring factor α_N (k_N = α_N G / R)")
    alpha_t: float = Field(2.0 / 3.0, ge=0.0, description="tangential spring factor α_T (k_T = α_T G / R)")
    element_thickness: Length = Field(0.5, description="thickness h of the viscous-spring boundary elements")
    min_source_distance: Length = Field(2.0, description="lower bound on R, the source-to-boundary distance")


class Damping(FstModel):
    """Rayleigh damping: each material's ratio is matched at both ends of this range (seed eq. 8)."""

    min_frequency: Frequency = 4.0
    max_frequency: Frequency | None = Field(None, description="default: mesh.max_frequency")


class Reduction(FstModel):
    """Settings of the reduced (moment-matching) model."""

    tolerance: float = Field(0.02, gt=0.0, lt=0.5, description="relative error accepted at a check frequency")
    moments: int = Field(3, ge=1, le=8, description="moments matched per expansion frequency")
    initial_points: int = Field(3, ge=1, le=12)
    max_points: int = Field(10, ge=1, le=30)
    min_frequency: Frequency = 2.0


class Site(PresetModel):
    """The FST-tunnel-soil-building site."""

    presets = {
        "seed_hotel": {
            "soil": {"preset": "seed_table3"},
            "tunnel": {
                "cell_widths": [5.0, 5.0],
                "cell_height": 6.2,
                "wall_thickness": 0.7,
                "middle_wall_thickness": 0.7,
                "roof_thickness": 0.8,
                "invert_thickness": 1.0,
                "cover_depth": 0.0,
                "centre_y": 0.0,
                "material": {"preset": "c35"},
            },
            "building": {
                "storeys": 6,
                "storey_height": 3.6,
                "bays_x": [7.2, 7.2, 7.2, 7.2],
                "bays_y": [5.7, 5.7, 5.7, 5.7],
                "origin_x": 0.0,
                "centre_y": 0.0,
                "slab_thickness": 0.2,
                "column_size": 0.7,
                "walls": [],
                "foundation": "integral",
                "raft_thickness": 0.8,
                "material": {"preset": "c35"},
            },
            # 30 Hz is what builds and reduces within 10 minutes and 8 GB on a 2-core machine
            # (docs/site.md, "Speed and size").
            "mesh": {"max_frequency": 30.0},
            "receivers": [
                {"name": "A", "x": 10.8, "y": -2.85},
                {"name": "B", "x": 10.8, "y": -8.55},
                {"name": "C", "x": 3.6, "y": -8.55},
            ],
        }
    }
    preset_sources = {
        "seed_hotel": "Seed paper: Table 3 soil, a two-cell box tunnel built integrally with a hotel "
        "above it. The seed gives no building or tunnel dimensions: the ones here are assumed and "
        "listed in docs/site.md."
    }

    soil: Soil
    tunnel: Tunnel = Field(default_factory=Tunnel)
    building: Building | None = Field(default_factory=Building)
    supports: Supports = Field(default_factory=Supports)
    receivers: list[Receiver] = Field(default_factory=list)
    mesh: MeshSettings = Field(default_factory=MeshSettings)
    boundary: Boundary = Field(default_factory=Boundary)
    damping: Damping = Field(default_factory=Damping)
    reduction: Reduction = Field(default_factory=Reduction)
    coupling: Literal["spring_forces", "slab_in_site"] = Field(
        "spring_forces",
        description="how the track loads the site: 'spring_forces' (the track's slabs on a rigid base, their "
        "steel-spring forces on the invert) or 'slab_in_site' (the seed's: the fastener forces on slabs that "
        "stand on their springs on the flexible invert); docs/site.md, 'Two couplings'",
    )

    @model_serializer(mode="wrap")
    def _omit_default_coupling(self, handler):
        # The default coupling is left out of dumps, so that the site and case hashes of
        # every input written before the field existed stay what they were.
        data = handler(self)
        if isinstance(data, dict) and data.get("coupling") == "spring_forces":
            data.pop("coupling")
        return data

    @property
    def elements_per_wavelength(self) -> float:
        """Elements per wavelength in force: the mesh setting or the element's default."""
        if self.mesh.elements_per_wavelength is not None:
            return self.mesh.elements_per_wavelength
        return 2.5 if self.mesh.element == "hex20" else 6.0

    @property
    def rayleigh_range_hz(self) -> tuple[float, float]:
        hi = self.damping.max_frequency or self.mesh.max_frequency
        return self.damping.min_frequency, hi

    @model_validator(mode="after")
    def _consistent(self):
        lo, hi = self.rayleigh_range_hz
        if not lo < hi:
            raise ValueError(f"damping.min_frequency ({lo:g} Hz) must be below the upper limit ({hi:g} Hz)")
        if self.tunnel.invert_bottom >= self.mesh.depth:
            raise ValueError(
                f"mesh.depth ({self.mesh.depth:g} m) must exceed the tunnel invert bottom "
                f"({self.tunnel.invert_bottom:g} m)"
            )
        if self.building is not None:
            b = self.building
            floors = range(1, b.storeys + 1)
            x0, x1 = b.footprint_x
            y0, y1 = b.footprint_y
            for i, r in enumerate(self.receivers):
                fl = floors if r.floors == "all" else r.floors
                bad = [f for f in fl if f not in floors]
                if bad:
                    raise ValueError(f"receivers[{i}] ({r.name!r}): floors {bad} do not exist (1..{b.storeys})")
                if not (x0 <= r.x <= x1 and y0 <= r.y <= y1):
                    raise ValueError(
                        f"receivers[{i}] ({r.name!r}) at ({r.x:g}, {r.y:g}) m is outside the building "
                        f"footprint x {x0:g}..{x1:g}, y {y0:g}..{y1:g} m"
                    )
        elif self.receivers:
            raise ValueError("receivers are placed on floors, but the site has no building")
        names = [r.name for r in self.receivers]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"receiver names must be unique; repeated: {', '.join(dup)}")
        from ..site.sizing import check_mesh_resolution

        check_mesh_resolution(self)
        return self
