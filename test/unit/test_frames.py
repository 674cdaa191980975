"""The vehicle's static frames (no ROS): drives at +-d_hd, sensor mounts, the NED and FRD helpers."""

import numpy as np
import pytest

from maarco_sim.frames import SENSORS, FrameNames, static_transforms
from maarco_sim.parameters import SIM_NODE_PARAMETERS


def _rotate(q_xyzw: tuple[float, float, float, float], v: list[float]) -> np.ndarray:
    x, y, z, w = q_xyzw
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return np.asarray(r.T @ np.array(v))  # a vector of the parent in the child's axes


def test_every_frame_is_there_with_the_drives_at_their_offsets() -> None:
    mounts = {sensor: SIM_NODE_PARAMETERS.default(f"{sensor}_mount") for sensor in SENSORS}
    transforms = {t.child: t for t in static_transforms(0.335, mounts)}
    assert set(transforms) == {
        "odom_ned",
        "base_link_frd",
        "drive_left",
        "drive_right",
        "imu_link",
        "pressure_link",
        "dvl_link",
        "gps_link",
        "altimeter_link",
        "ice_range_link",
    }
    assert transforms["drive_left"].translation == (0.0, 0.335, 0.0)
    assert transforms["drive_right"].translation == (0.0, -0.335, 0.0)
    assert transforms["dvl_link"].translation[2] < 0 < transforms["gps_link"].translation[2]
    beam = _rotate(transforms["altimeter_link"].rotation_xyzw, [0, 0, -1])  # the body's down, in its axes
    np.testing.assert_allclose(beam, [1, 0, 0], atol=1e-12)  # along its x: the beam (REP-117)
    assert all(t.parent == "base_link" for name, t in transforms.items() if name != "odom_ned")


def test_the_ned_and_frd_helpers_point_their_axes_the_marine_way() -> None:
    transforms = {t.child: t for t in static_transforms(0.335, {s: (0.0,) * 6 for s in SENSORS})}
    ned = transforms["odom_ned"].rotation_xyzw
    # ENU east (odom x) is NED's y, ENU north (odom y) is NED's x, up is -down.
    np.testing.assert_allclose(_rotate(ned, [1, 0, 0]), [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(_rotate(ned, [0, 1, 0]), [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(_rotate(ned, [0, 0, 1]), [0, 0, -1], atol=1e-12)
    frd = transforms["base_link_frd"].rotation_xyzw
    np.testing.assert_allclose(_rotate(frd, [0, 1, 0]), [0, -1, 0], atol=1e-12)  # left is -right
    np.testing.assert_allclose(_rotate(frd, [1, 0, 0]), [1, 0, 0], atol=1e-12)


def test_frame_names_and_mount_poses_are_parameters() -> None:
    mounts = {s: (0.0,) * 6 for s in SENSORS} | {"imu": (0.1, 0.0, 0.0, 0.0, 0.0, np.pi / 2)}
    transforms = {t.child: t for t in static_transforms(0.2, mounts, FrameNames("world", "hull"))}
    assert transforms["world_ned"].parent == "world" and transforms["hull_frd"].parent == "hull"
    assert transforms["imu_link"].translation == (0.1, 0.0, 0.0)
    assert transforms["imu_link"].rotation_xyzw == pytest.approx((0.0, 0.0, np.sqrt(0.5), np.sqrt(0.5)))
