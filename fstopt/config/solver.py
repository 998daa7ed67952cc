"""Time integration inputs for the train-track dynamics."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from .base import FstModel
from .units import Distance, Length, Time, quantity


class Solver(FstModel):
    """Zhai explicit integration settings, the modelled length and what is recorded.

    Every length left out gets a default from the train and the track
    (docs/dynamics.md, "Track length and duration"): the train stands fully
    on the track at t = 0 with a clear margin to the simply supported start,
    runs over the recorded zone and stops with its last wheelset past it.
    """

    time_step: Time = 1e-4
    psi: float = Field(0.5, ge=0, le=1)
    phi: float = Field(0.5, ge=0, le=1)
    on_unstable_step: Literal["refuse", "adapt"] = "refuse"
    rail_modes: int | None = Field(None, ge=1, description="modes per rail and direction; default 2L/d capped by stability")
    track_length: Length | None = None
    duration: Time | None = None
    output_step: Time = Field(
        5e-4, description="recording interval; forces are means over each interval (box anti-alias filter)"
    )
    train_start: Distance | None = Field(None, description="position of the leading wheelset at t = 0")
    record_start: Distance | None = Field(None, description="start of the recorded zone (fastener and spring forces)")
    record_length: Length | None = Field(
        None, description="length of the recorded zone; default three slabs (75 m for 25 m slabs), or 30 m"
    )
    end_margin: Length = Field(
        12.5, description="rail kept free of wheels at both ends so the simply supported ends do not matter"
    )
    lead: Length | None = Field(
        None, description="distance the train runs before and after the recorded zone; default one slab, or 10 m"
    )
    rail_output_points: list[Distance] | None = Field(None, description="x of recorded rail displacements; default zone middle")
    slab_output_points: list[Distance] | None = Field(None, description="x of recorded slab displacements; default zone middle")
    creep_rail_velocity: Literal["lateral_vertical", "all", "none"] = Field(
        "lateral_vertical",
        description="rail velocities seen by the spatial creepages. 'lateral_vertical' (default) is meant for the "
        "default Δt = 1e-4 s: below 5e-5 s its partial kinematics give a spurious ~700 Hz oscillation. 'all' adds "
        "the rail roll rate (consistent kinematics, the same results as the default; needs Δt ≤ 5e-5 s); "
        "'none' leaves the rail velocities out (docs/dynamics.md)",
    )
    start: Literal["static", "rest"] = Field(
        "static",
        description="initial state: 'static' is the static equilibrium with the velocities of the deflection bowl "
        "carried at the train speed (no start-up jolt); 'rest' is the same equilibrium at zero velocity, as codes "
        "that start a static solution moving do (a start-up transient before the recorded zone)",
    )
    divergence_displacement: quantity("m", gt=0) = Field(
        0.2, description="a displacement beyond this stops the run as diverged"
    )

    @model_validator(mode="after")
    def _output_step_not_below_time_step(self) -> "Solver":
        if self.output_step < self.time_step * (1 - 1e-9):
            raise ValueError(
                f"output_step {self.output_step:g} s is shorter than time_step {self.time_step:g} s; "
                "the output step must be at least one time step"
            )
        return self
