"""Track inputs: rail, fasteners, floating slabs and their steel springs."""

from __future__ import annotations

import warnings
from typing import Literal

from pydantic import Field, model_validator

from .base import PresetModel
from .units import (
    Area,
    Damping,
    DampingRatio,
    Density,
    Frequency,
    Length,
    Mass,
    MassPerLength,
    Modulus,
    PoissonRatio,
    Ratio,
    RotationalStiffness,
    SecondMomentOfArea,
    Stiffness,
    TorsionalRigidity,
    quantity,
)

RotationalDamping = quantity("N*m*s/rad", ge=0)


class Rail(PresetModel):
    """One rail, a beam on discrete supports (vertical, lateral and torsional motion)."""

    presets = {
        "chn60": {
            "youngs_modulus": 2.059e11,
            "shear_modulus": 7.7e10,
            "density": 7850.0,
            "area": 7.745e-3,
            "second_moment_vertical": 3.217e-5,
            "second_moment_lateral": 5.24e-6,
            "torsional_rigidity": 1.9587e5,
            "polar_moment": 3.741e-5,
            "shear_factor": 0.4,
        },
        "seed_table2": {
            "youngs_modulus": 2.1e11,
            "shear_modulus": 7.7e10,
            "density": 7850.0,
            "area": 7.745e-3,
            "second_moment_vertical": 3.217e-5,
            "second_moment_lateral": 5.24e-6,
            "torsional_rigidity": 1.9587e5,
            "polar_moment": 3.741e-5,
            "shear_factor": 0.4,
        },
    }
    preset_sources = {
        "chn60": "CHN60 rail (GB/T 2585): E, I_y, A, mass 60.64 kg/m; I_z, GK, I_0 as commonly "
        "quoted in vehicle-track coupled dynamics literature (overridable).",
        "seed_table2": "Seed paper Table 2 (E 210,000 MN/m², I 3.217e-5 m⁴, ρ 7850, A 7.745e-3 m², "
        "G 77,000 MN/m², shear factor 0.4); lateral and torsional properties from CHN60.",
    }

    youngs_modulus: Modulus
    shear_modulus: Modulus
    density: Density
    area: Area
    second_moment_vertical: SecondMomentOfArea
    second_moment_lateral: SecondMomentOfArea
    torsional_rigidity: TorsionalRigidity
    polar_moment: SecondMomentOfArea
    shear_factor: Ratio = Field(gt=0, le=1)
    theory: Literal["timoshenko", "euler"] = Field(
        "timoshenko", description="beam theory of vertical bending (lateral bending is always Euler-Bernoulli)"
    )
    # CHN60 section: centroid 81.2 mm above the base (I/W_base = 3217/396 cm), 94.9 mm below the
    # head top (I/W_head = 3217/339 cm), foot 150 mm wide. Used by the lateral and torsional coupling.
    head_height: Length = Field(0.0949, description="rail head top above the centroid (contact height)")
    foot_height: Length = Field(0.0812, description="rail base below the centroid (where fasteners act)")
    foot_half_width: Length = 0.075

    @property
    def mass_per_length(self) -> float:
        return self.density * self.area


class Fastener(PresetModel):
    """Rail fastener: Kelvin elements (vertical, lateral) between rail and slab."""

    presets = {
        "seed_table2": {
            "stiffness": 3.0e7,
            "damping": 7.5e4,
            "lateral_stiffness": 2.0e7,
            "lateral_damping": 6.0e4,
            "spacing": 0.595,
        }
    }
    preset_sources = {
        "seed_table2": "Seed paper Table 2 (vertical 30 MN/m, 7.5e4 N·s/m, spacing 0.595 m); "
        "lateral values are typical, not from the seed (overridable).",
    }

    stiffness: Stiffness
    damping: Damping
    lateral_stiffness: Stiffness
    lateral_damping: Damping
    spacing: Length
    rotational_stiffness: RotationalStiffness | None = Field(
        None, description="restraint of rail roll by the pad; default k_v b²/3 (uniform pad under a foot of half width b)"
    )
    rotational_damping: RotationalDamping | None = Field(None, description="default c_v b²/3")

    def rotation(self, foot_half_width_m: float) -> tuple[float, float]:
        """Rotational stiffness [N·m/rad] and damping [N·m·s/rad] of one fastener against rail roll."""
        b2 = foot_half_width_m**2 / 3.0
        k = self.rotational_stiffness if self.rotational_stiffness is not None else self.stiffness * b2
        c = self.rotational_damping if self.rotational_damping is not None else self.damping * b2
        return float(k), float(c)


class Block(PresetModel):
    """A discrete support block under each fastener (one mass on its own bearing to a rigid base)."""

    presets = {
        "rose_block": {
            "mass": 1150.0,
            "stiffness": 5.0e6,
            "damping": 7.6e3,
            "lateral_stiffness": 5.0e6,
            "lateral_damping": 7.6e3,
        }
    }
    preset_sources = {
        "rose_block": "Discrete-block support of the ROSE comparison case (1150 kg on 5.0 MN/m, 7.6 kN·s/m); "
        "lateral values assumed equal to vertical.",
    }

    mass: Mass
    stiffness: Stiffness
    damping: Damping
    lateral_stiffness: Stiffness
    lateral_damping: Damping


class Bearing(PresetModel):
    """Steel-spring bearings under a floating slab: Kelvin elements."""

    presets = {
        "seed_table2": {
            "stiffness": 6.6e6,
            "damping": 4.9e4,
            "lateral_stiffness": 6.6e6,
            "lateral_damping": 4.9e4,
            "spacing": 1.19,
            "per_section": 2,
            "lateral_semi_span": 1.5,
        }
    }
    preset_sources = {
        "seed_table2": "Seed paper Table 2: 6.6 MN/m at 1.19 m. Damping printed as 4.9 MN·s/m, "
        "which gives a damping ratio near 19 for one spring carrying 1/44 of the slab; read as a "
        "misprint of 4.9e4 N·s/m (ratio ≈ 0.19). Lateral values assumed equal to vertical; springs "
        "assumed at ±1.5 m from the slab centre line (not stated in the seed).",
    }

    stiffness: Stiffness
    damping: Damping
    lateral_stiffness: Stiffness
    lateral_damping: Damping
    spacing: Length
    per_section: int = Field(2, ge=2)
    lateral_semi_span: Length = Field(1.5, description="half the lateral distance between the outer springs of a section")


class Slab(PresetModel):
    """A floating slab: a thin plate vertically, a rigid body laterally and in yaw."""

    presets = {
        "seed_table2": {
            "length": 25.0,
            "width": 4.2,
            "thickness": 0.42,
            "density": 2500.0,
            "youngs_modulus": 3.5e10,
            "poisson_ratio": 0.25,
            "bearing": {"preset": "seed_table2"},
        }
    }
    preset_sources = {"seed_table2": "Seed paper Table 2 (25 m × 4.2 m × 0.42 m, 2500 kg/m³, E 35,000 MN/m², ν 0.25)."}

    length: Length
    width: Length
    thickness: Length
    density: Density
    youngs_modulus: Modulus
    poisson_ratio: PoissonRatio
    bearing: Bearing
    max_frequency: Frequency = Field(
        250.0, description="free-plate modes up to this frequency are kept (rigid bounce, pitch, roll always)"
    )
    ritz_terms_length: int = Field(32, ge=2, le=80, description="Legendre terms along the slab in the plate Ritz basis")
    ritz_terms_width: int = Field(8, ge=2, le=30, description="Legendre terms across the slab")
    modal_damping_ratio: DampingRatio = Field(0.0, description="material damping of the plate modes (springs add their own)")

    @property
    def mass(self) -> float:
        return self.length * self.width * self.thickness * self.density

    @model_validator(mode="after")
    def _springs_fit_and_damping_plausible(self) -> "Slab":
        """Springs must fit on the slab; an overdamped spring is almost surely a unit slip (warned)."""
        b = self.bearing
        if b.spacing > self.length:
            raise ValueError(f"bearing spacing {b.spacing:g} m is longer than the slab ({self.length:g} m)")
        if 2 * b.lateral_semi_span > self.width:
            raise ValueError(
                f"bearing.lateral_semi_span {b.lateral_semi_span:g} m puts springs outside the {self.width:g} m wide slab"
            )
        from ..track.layout import sections_per_slab

        n = sections_per_slab(self.length, b.spacing) * b.per_section
        ratio = b.damping / (2.0 * (b.stiffness * self.mass / n) ** 0.5)
        if ratio > 1.0:
            warnings.warn(
                f"slab.bearing.damping {b.damping:g} N·s/m gives each of the {n} springs a damping ratio of "
                f"{ratio:.1f} (> 1) on its share of the slab; steel springs are near 0.05-0.2 "
                "(a unit misprint, e.g. MN·s/m for N·s/m?)",
                stacklevel=2,
            )
        return self


class Track(PresetModel):
    """The whole track: two rails on fasteners on a support (floating slabs or rigid base)."""

    presets = {
        "seed_fst": {
            "rail": {"preset": "seed_table2"},
            "fastener": {"preset": "seed_table2"},
            "slab": {"preset": "seed_table2"},
            "support": "floating_slab",
            "gauge_half": 0.7465,
        }
    }
    preset_sources = {"seed_fst": "Seed paper Table 2 steel-spring floating-slab track."}

    rail: Rail
    fastener: Fastener
    slab: Slab | None = None
    block: Block | None = None
    support: Literal["floating_slab", "rigid", "discrete_blocks"] = "floating_slab"
    gauge_half: Length = 0.7465
    rail_mass_per_length: MassPerLength | None = None
    rail_count: Literal[1, 2] = Field(
        2, description="2: left and right rails; 1: a single rail under a half car (2-D verification cases)"
    )

    @model_validator(mode="after")
    def _support_has_its_data(self) -> "Track":
        if self.support == "floating_slab" and self.slab is None:
            raise ValueError("support 'floating_slab' needs a 'slab' section")
        if self.support == "discrete_blocks" and self.block is None:
            raise ValueError("support 'discrete_blocks' needs a 'block' section")
        return self

    @property
    def rail_mass(self) -> float:
        """Rail mass per length [kg/m]: the explicit value, else ρA."""
        return self.rail_mass_per_length if self.rail_mass_per_length is not None else self.rail.mass_per_length
