"""A scenario: everything one coupled simulation needs, resolved to SI."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from pydantic import Field

from .. import __version__
from .assessment import Assessment
from .base import FstModel
from .irregularity import Irregularity
from .site import Site
from .solver import Solver
from .track import Track
from .vehicle import Train


class Scenario(FstModel):
    """One case: train, track, irregularity, integration, site and assessment."""

    name: str = "scenario"
    seed: int = Field(0, ge=0, description="seed of every random draw of this case")
    train: Train
    track: Track
    irregularity: Irregularity = Field(default_factory=lambda: Irregularity(preset="smooth"))
    solver: Solver = Field(default_factory=Solver)
    site: Site | None = None
    assessment: Assessment = Field(default_factory=Assessment)
    compare: dict[str, Any] | None = Field(
        None,
        description="overrides by dotted path (e.g. {train.speed: 140 km/h}) of a second case that "
        "`fstopt simulate` runs after this one and draws beside it, as the seed's Fig. 9; sweeps ignore it",
    )

    def compared(self) -> "Scenario":
        """The comparison case: this scenario with the ``compare`` overrides (and no comparison of its own)."""
        from .errors import InputError
        from .loader import scenario_from_dict

        if not self.compare:
            raise InputError("this scenario has no 'compare' block")
        data = self.model_dump(mode="json", exclude={"compare"})
        data["name"] = f"{self.name}_compare"
        try:
            return scenario_from_dict(data, set=self.compare)
        except InputError as exc:
            raise InputError(f"the comparison case (field 'compare'): {exc}") from None

    def case_hash(self) -> str:
        """Identity of the case: the resolved inputs and the fstopt version (not the name or the comparison)."""
        payload = json.dumps(
            {"scenario": self.model_dump(mode="json", exclude={"name", "compare"}), "version": __version__},
            sort_keys=True,
        )
        return hashlib.sha256(payload.encode()).hexdigest()[:16]
