"""Everything the simulator publishes, serialized, in the order it publishes it: one place for
sim_node and for headless runs, so that both write the same streams on the same schedule.

Once: /tf_static and robot_description. After each step: odometry (the controller answers it), drive
state, the sliding mass's state (with sliding_mass), /tf, the sensors' readings of the step, the
markers and (with realism) the water current (10 Hz of sim time), /diagnostics (1 Hz), and /clock
last.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence

from rclpy.serialization import serialize_message
from std_msgs.msg import String

from maarco_ros import names
from maarco_ros.diagnostics import diagnostic_array
from maarco_ros.ros_time import to_ros_time
from maarco_ros.wire import encode_clock, encode_stamped
from maarco_sim.conversions import (
    serialized_drive_state,
    serialized_odometry,
    serialized_readings,
    serialized_static_tf,
    serialized_tf,
)
from maarco_sim.frames import SENSORS, FrameNames
from maarco_sim.health import SimulatorHealth
from maarco_sim.markers import MARKER_PERIOD_NS, VehicleMarkers
from maarco_sim.model.terrain import GroundPlane, Surface
from maarco_sim.sensors import SampleSchedule, SensorSample, SensorSuite
from maarco_sim.settings import sensor_config
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator
from maarco_sim.urdf import robot_description

Message = tuple[str, int, bytes]  # topic (relative unless absolute), stamp [ns], serialized message


def sensed_faces(sim: Simulator) -> list[Surface]:
    """What the vehicle's altimeter and DVL range to: its world's ground (an ice sheet's top
    and underside) and the sea floor."""
    realism = sim.realism
    faces = realism.ground.faces() if realism.ground is not None else []
    if realism.floor is not None:
        faces.append(GroundPlane(realism.floor.floor_z))
    return faces


def imu_acceleration(sim: Simulator) -> Callable[[list[float], list[float]], list[float]] | None:
    """What an IMU sample takes of the plant when it is noted: the real vehicle's nu_dot (it depends
    on the water current of that instant); None for the paper's model, which the readings compute."""
    return sim.body_acceleration if sim.realistic else None


def sample_schedule(sim: Simulator, config: SimConfig) -> SampleSchedule:
    """The sensors' sampling of sim_node's config from the simulator's time on, to attach where the
    readings are computed in another process (headless's bag writer): `sim.observers.append(it.observe)`."""
    return SampleSchedule(sensor_config(config).rates, sim.time_ns, imu_acceleration(sim))


class SimulatorOutputs:
    """The messages of one simulator, from sim_node's config; attaches the sensors to it."""

    def __init__(self, sim: Simulator, config: SimConfig, mode: str, wall_now: float) -> None:
        self.sim = sim
        self.frames = FrameNames(config.world_frame, config.body_frame)
        self.publish_tf = config.publish_tf
        self.surface_z = config.surface_z
        self.mounts = {sensor: getattr(config, f"{sensor}_mount") for sensor in SENSORS}
        self.sensors = SensorSuite(
            sim.model, sensor_config(config), sim.time_ns, imu_acceleration(sim), sensed_faces(sim)
        )
        sim.observers.append(self.sensors.schedule.observe)
        self.health = SimulatorHealth(sim, mode, wall_now)
        self.next_markers_ns = sim.time_ns
        self.markers = VehicleMarkers(sim, self.frames)

    def static(self) -> list[Message]:
        """/tf_static and robot_description (both latched), stamped with the start."""
        sim, stamp = self.sim, to_ros_time(self.sim.time_ns)
        params = sim.model.params
        urdf = String(data=robot_description(params, self.mounts, self.frames))
        return [
            (names.TF_STATIC, sim.time_ns, serialized_static_tf(stamp, params.d_hd, self.mounts, self.frames)),
            (names.ROBOT_DESCRIPTION, sim.time_ns, serialize_message(urdf)),
        ]

    def stepped(self) -> None:
        """After each step the simulator advanced (the health report counts them)."""
        self.health.stepped()

    def step(self, wall_now: float, paused: bool, samples: Sequence[SensorSample] | None = None) -> Iterator[Message]:
        """What the current state publishes, in order, each message made as it is asked for: the
        odometry (the controller's input) and the drive state (its input on the ground) go out
        before the sensors' readings and the rest are computed. `samples`: the sensors' samples of
        the step, where another process noted them (headless's bag writer, which reports a replica
        restored from Simulator.snapshot); by default what the sensors noted here."""
        sim = self.sim
        t = sim.time_ns
        yield names.ODOM, t, serialized_odometry(sim, self.frames)
        yield names.DRIVE_STATE, t, serialized_drive_state(sim, self.frames)
        stamp = to_ros_time(t)
        if sim.realism.sliding_mass is not None:
            position, velocity = sim.sliding_mass
            values = (position, velocity, sim.mass_command, sim.mass_saturated, sim.rejected_mass_commands)
            mass = encode_stamped("maarco_msgs/msg/SlidingMassState", stamp, self.frames.body, values)
            yield names.SLIDING_MASS_STATE, t, mass
        if self.publish_tf:
            yield names.TF, t, serialized_tf(sim, self.frames)
        yield from serialized_readings(self.sensors.take(samples), self.frames)
        if t >= self.next_markers_ns:
            self.next_markers_ns += MARKER_PERIOD_NS * ((t - self.next_markers_ns) // MARKER_PERIOD_NS + 1)
            yield names.MARKERS, t, self.markers.serialized(stamp, sim, self.surface_z)
            if sim.current is not None:
                velocity = sim.current.velocity.tolist()  # [m/s] in the world frame
                current = encode_stamped("geometry_msgs/msg/Vector3Stamped", stamp, self.frames.world, velocity)
                yield names.WATER_CURRENT, t, current
        if self.health.due():
            statuses = self.health.report(wall_now, paused)
            yield names.DIAGNOSTICS, t, serialize_message(diagnostic_array(stamp, statuses))
        yield names.CLOCK, t, encode_clock(stamp)
