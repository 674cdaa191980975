"""The vehicle's frames as TF sees them (REP-103, REP-105; ROS-free): the static transforms of
/tf_static and their names.

    odom -> odom_ned                     the marine NED helper (x north, y east, z down), as MAVROS
                                         and ArduSub publish it
    base_link -> base_link_frd           the FRD body helper (x forward, y right, z down)
    base_link -> drive_left, drive_right the drive centres, (0, +-d_hd, 0)
    base_link -> imu_link, pressure_link, dvl_link, gps_link, altimeter_link, ice_range_link
                                         the sensor mounts (parameters)

`odom -> base_link` itself is dynamic (the odometry pose); `sim_node` publishes it on /tf.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence

from maarco_sim.model.kinematics import quaternion_from_euler

SENSORS = ("imu", "pressure", "dvl", "gps", "altimeter", "ice_range")
_HALF_SQRT2 = math.sqrt(0.5)
# ENU -> NED: x and y swapped, z flipped, a rotation of pi about (1, 1, 0)/sqrt(2); FLU -> FRD: pi about x.
ODOM_TO_NED_XYZW = (_HALF_SQRT2, _HALF_SQRT2, 0.0, 0.0)
BASE_TO_FRD_XYZW = (1.0, 0.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class StaticTransform:
    """child's pose in parent: translation [m] and rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: tuple[float, float, float]
    rotation_xyzw: tuple[float, float, float, float]


@dataclasses.dataclass(frozen=True)
class FrameNames:
    """Frame names (parameters of sim_node); the helpers and sensors are named after these."""

    world: str = "odom"
    body: str = "base_link"

    def sensor(self, sensor: str) -> str:
        return f"{sensor}_link"


DEFAULT_FRAMES = FrameNames()


def pose_transform(parent: str, child: str, pose: Sequence[float]) -> StaticTransform:
    """A transform from a mount pose [x, y, z, roll, pitch, yaw] [m, rad] of child in parent."""
    w, x, y, z = quaternion_from_euler(pose[3], pose[4], pose[5]).tolist()
    return StaticTransform(parent, child, (float(pose[0]), float(pose[1]), float(pose[2])), (x, y, z, w))


def static_transforms(
    d_hd: float, mounts: Mapping[str, Sequence[float]], names: FrameNames = DEFAULT_FRAMES
) -> list[StaticTransform]:
    """Every static transform of the vehicle: the helpers, the drives at (0, +-d_hd, 0) [m], and
    each sensor of SENSORS at its mount pose in the body frame."""
    body = names.body
    transforms = [
        StaticTransform(names.world, f"{names.world}_ned", (0.0, 0.0, 0.0), ODOM_TO_NED_XYZW),
        StaticTransform(body, f"{body}_frd", (0.0, 0.0, 0.0), BASE_TO_FRD_XYZW),
        StaticTransform(body, "drive_left", (0.0, d_hd, 0.0), (0.0, 0.0, 0.0, 1.0)),
        StaticTransform(body, "drive_right", (0.0, -d_hd, 0.0), (0.0, 0.0, 0.0, 1.0)),
    ]
    transforms += [pose_transform(body, names.sensor(sensor), mounts[sensor]) for sensor in SENSORS]
    return transforms
