"""Which of the real vehicle's effects the simulator runs (docs/realism.md), ROS-free: every one a
separate switch, all off in the `default` and `paper` presets (the paper's code path then runs
untouched, bit for bit) and on in `realistic`.
"""

from __future__ import annotations

import dataclasses

from maarco_sim.model.current import CurrentSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.sea_floor import SeaFloorSettings
from maarco_sim.model.sliding_mass import SlidingMassSettings
from maarco_sim.model.terrain import GroundSettings
from maarco_sim.model.water_ballast import PumpSettings, SurfaceSettings


@dataclasses.dataclass(frozen=True)
class RealismSettings:
    """The switches and figures of sim_node's realism parameters (`maarco_sim.simulator.realism_settings`
    makes them from a SimConfig)."""

    water_ballast: bool = False  # ballast as water in the drums (mass, CG, inertia, pumps)
    pumps: PumpSettings = dataclasses.field(default_factory=PumpSettings)
    initial_fill: tuple[float, float] = (0.5, 0.5)  # [-] of each drum, with water_ballast
    surface: SurfaceSettings | None = None  # the sliced hydrostatics near the surface; None: always deep
    current: CurrentSettings = dataclasses.field(default_factory=CurrentSettings)
    screws: ScrewSettings | None = None  # thrust from the screws' rotation; None: ideal force drives
    floor: SeaFloorSettings | None = None  # the sea floor; None: none
    sliding_mass: SlidingMassSettings | None = None  # the pitch actuator's servo; None: none
    ground: GroundSettings | None = None  # the ground the screws drive on (docs/terrain.md); None: none

    @property
    def active(self) -> bool:
        """Anything beyond the paper's model is on."""
        return (
            self.water_ballast
            or self.current.active
            or self.surface is not None
            or self.screws is not None
            or self.floor is not None
            or self.sliding_mass is not None
            or self.ground is not None
        )
