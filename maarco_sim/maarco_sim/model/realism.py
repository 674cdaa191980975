"""Which of the real vehicle's effects the simulator runs (docs/realism.md), ROS-free: every one a
separate switch, all off in the `default` and `paper` presets (the paper's code path then runs
untouched, bit for bit) and on in `realistic`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from maarco_sim.model.current import CurrentSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.sea_floor import SeaFloorSettings
from maarco_sim.model.water_ballast import PumpSettings, SurfaceSettings


@dataclasses.dataclass(frozen=True)
class RealismSettings:
    """The switches and figures of sim_node's realism parameters."""

    water_ballast: bool = False  # ballast as water in the drums (mass, CG, inertia, pumps)
    pumps: PumpSettings = dataclasses.field(default_factory=PumpSettings)
    initial_fill: tuple[float, float] = (0.5, 0.5)  # [-] of each drum, with water_ballast
    surface: SurfaceSettings | None = None  # the sliced hydrostatics near the surface; None: always deep
    current: CurrentSettings = dataclasses.field(default_factory=CurrentSettings)
    screws: ScrewSettings | None = None  # thrust from the screws' rotation; None: ideal force drives
    floor: SeaFloorSettings | None = None  # the sea floor; None: none

    @property
    def active(self) -> bool:
        """Anything beyond the paper's model is on."""
        return (self.water_ballast or self.current.active or self.surface is not None or self.screws is not None
                or self.floor is not None)  # fmt: skip

    @classmethod
    def from_mapping(cls, p: Mapping[str, Any]) -> RealismSettings:
        """From sim_node's resolved parameters (SIM_NODE_PARAMETERS.resolve)."""
        return cls(
            water_ballast=bool(p["water_ballast"]),
            pumps=PumpSettings(p["fill_time_constant"], p["pump_flow_max"]),
            initial_fill=(float(p["initial_fill"][0]), float(p["initial_fill"][1])),
            surface=SurfaceSettings(float(p["surface_z"]), int(p["hydrostatic_slices"])) if p["surface"] else None,
            current=CurrentSettings(
                mean=tuple(p["current_mean"]),
                sigma=tuple(p["current_sigma"]),
                time_constant=float(p["current_time_constant"]),
                seed=int(p["current_seed"]),
            ),
            screws=ScrewSettings(float(p["screw_n_max"]), float(p["screw_motor_time_constant"]),
                                 float(p["screw_lead"]), float(p["screw_efficiency"])) if p["screw_drives"] else None,
            floor=SeaFloorSettings(float(p["surface_z"]) - float(p["sea_floor_depth"]), float(p["floor_stiffness"]),
                                   float(p["floor_damping"])) if p["sea_floor_depth"] > 0 else None,
        )  # fmt: skip
