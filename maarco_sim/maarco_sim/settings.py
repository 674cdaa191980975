"""What a SimConfig sets up, ROS-free: the drives' dynamics, the real vehicle's effects and the
sensors, each the library's own settings type built from the config's typed fields."""

from __future__ import annotations

import dataclasses

from maarco_ros.parameter_table import ParameterError
from maarco_sim.frames import SENSORS as MOUNTED
from maarco_sim.model import ActuatorDynamics
from maarco_sim.model.current import CurrentSettings
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.sea_floor import SeaFloorSettings
from maarco_sim.model.sliding_mass import SlidingMassSettings
from maarco_sim.model.terrain import ContactSettings, GroundSettings, IceSheet
from maarco_sim.model.water_ballast import PumpSettings, SurfaceSettings
from maarco_sim.sensors import STREAMS, SensorConfig
from maarco_sim.sim_config import OWN_FIELDS, SimConfig
from maarco_sim.world_file import World, WorldFileError, load_world


def _xyz(values: tuple[float, ...]) -> tuple[float, float, float]:
    return (values[0], values[1], values[2])


def actuator_dynamics(config: SimConfig) -> ActuatorDynamics:
    """The drives' lags and rate limits of a config (all 0: the paper's ideal drives)."""
    return ActuatorDynamics(
        config.thrust_time_constant, config.ballast_time_constant, config.thrust_rate_limit, config.ballast_rate_limit
    )


def realism_settings(config: SimConfig) -> RealismSettings:
    """The real vehicle's effects a config switches on (docs/realism.md); none in default and paper."""
    c = config
    return RealismSettings(
        water_ballast=c.water_ballast,
        pumps=PumpSettings(c.fill_time_constant, c.pump_flow_max),
        initial_fill=(c.initial_fill[0], c.initial_fill[1]),
        surface=SurfaceSettings(c.surface_z, c.hydrostatic_slices) if c.surface else None,
        current=CurrentSettings(_xyz(c.current_mean), _xyz(c.current_sigma), c.current_time_constant, c.current_seed),
        screws=ScrewSettings(
            c.screw_n_max, c.screw_motor_time_constant, c.screw_lead, c.screw_efficiency, c.screw_torque_max
        )
        if c.screw_drives
        else None,
        floor=SeaFloorSettings(c.surface_z - c.sea_floor_depth, c.floor_stiffness, c.floor_damping)
        if c.sea_floor_depth > 0
        else None,
        sliding_mass=SlidingMassSettings(
            c.sliding_mass_time_constant, c.sliding_mass_rate_max, c.sliding_mass_velocity_time_constant
        )
        if c.sliding_mass
        else None,
        ground=ground_settings(c),
    )


def ground_settings(config: SimConfig) -> GroundSettings | None:
    """The ground of the config's world file (none without one); ParameterError naming the file's
    key and line if it is bad, or if the screws that drive on it are off."""
    c = config
    if not c.world:
        if c.world_material or any(c.world_tilt) or c.tow_force:
            raise ParameterError("world_material, world_tilt and tow_force are a world's: give its file (world)")
        return None
    if not c.screw_drives:
        raise ParameterError(f"world {c.world!r} needs screw_drives (on in the realistic preset): screws drive on it")
    try:
        world = load_world(c.world)
    except WorldFileError as error:
        raise ParameterError(str(error)) from None
    world = _overridden(world, c)
    contact = ContactSettings(
        c.ground_normal_damping,
        c.ground_ice_stiffness,
        c.ground_friction_displacement,
        c.ground_shear_damping_ratio,
        c.ground_slip_speed,
        c.ground_lift_time_constant,
    )
    spec = world.sheet
    if spec is None:
        return GroundSettings(
            world.plane,
            world.material,
            contact,
            heightmap=world.heightmap,
            regions=world.regions,
            tow_force=c.tow_force,
        )
    try:
        sheet = IceSheet(spec.thickness, c.surface_z, c.vehicle.rho, spec.leads, spec.density, spec.edge_width)
    except ValueError as error:
        raise ParameterError(f"world {c.world!r}: {error}") from None
    return GroundSettings(world.plane, world.material, contact, sheet, world.underside_material, tow_force=c.tow_force)


def _overridden(world: World, config: SimConfig) -> World:
    """The world with sim_node's world_material and world_tilt in place of its own (ParameterError
    for a material it does not know, or a tilt of a ground that is not a plane)."""
    c = config
    if c.world_material:
        if c.world_material not in world.materials:
            known = ", ".join(sorted(world.materials))
            raise ParameterError(
                f"world_material: {c.world_material!r} is not a material of {c.world!r}; known: {known}"
            )
        world = dataclasses.replace(world, material=world.materials[c.world_material])
    if any(c.world_tilt):
        if world.sheet is not None or world.heightmap is not None:
            raise ParameterError(
                f"world_tilt: {c.world!r} is not a plane (an ice sheet floats level; tilt a height map's heights)"
            )
        slope = (world.plane.slope[0] + c.world_tilt[0], world.plane.slope[1] + c.world_tilt[1])
        world = dataclasses.replace(world, plane=dataclasses.replace(world.plane, slope=slope))
    return world


def sensor_config(config: SimConfig) -> SensorConfig:
    """The sensors' rates, mounts and noise figures of a config (docs/integration.md, Sensors): every
    field of SensorConfig that is a sim_node parameter of the same name, and the rest from theirs."""
    c = config
    same_names = {f.name: getattr(c, f.name) for f in dataclasses.fields(SensorConfig) if f.name in OWN_FIELDS}
    return SensorConfig(
        rates={sensor: getattr(c, f"{sensor}_rate") for sensor in STREAMS},
        mounts={sensor: getattr(c, f"{sensor}_mount") for sensor in MOUNTED},
        noise=c.sensor_noise,
        seed=c.sensor_seed,
        gps_datum=(c.gps_datum_latitude, c.gps_datum_longitude),
        **same_names,
    )
