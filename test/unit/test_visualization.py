"""The URDF and the markers (no DDS): the URDF's links and joints are /tf_static's frames under the
body; the markers draw the console, the drives with their fill, the thrust and the surface."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import MarkerArray

from maarco_sim.frames import SENSORS, static_transforms
from maarco_sim.markers import VehicleMarkers
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.simulator import Simulator
from maarco_sim.urdf import robot_description

MOUNTS = {sensor: SIM_NODE_PARAMETERS.default(f"{sensor}_mount") for sensor in SENSORS}


def test_the_urdf_has_the_links_of_tf_static() -> None:
    params = VehicleParams()
    robot = ET.fromstring(robot_description(params, MOUNTS))
    links = {link.get("name") for link in robot.iter("link")}
    static = [t for t in static_transforms(params.d_hd, MOUNTS) if t.parent == "base_link"]
    assert links == {"base_link"} | {t.child for t in static}
    joints = {j.find("child").get("link"): j for j in robot.iter("joint")}  # type: ignore[union-attr]
    for t in static:
        origin = joints[t.child].find("origin")
        assert origin is not None and joints[t.child].get("type") == "fixed"
        assert [float(v) for v in origin.get("xyz", "").split()] == pytest.approx(list(t.translation))
    drive = robot.find("link[@name='drive_left']/visual/geometry/cylinder")
    assert drive is not None and float(drive.get("radius", "0")) == params.r_hd


def test_markers_show_the_fill_the_thrust_and_the_surface_near_it() -> None:
    model = VehicleModel()
    sim = Simulator(model, [0.0, 0.0, 1.5, 0.0, 0.0, 0.0], 0)
    sim.command([2.0, -1.0, model.coeff.ballast_max, 0.0])  # left drive empty (lighter), right neutral
    sim.advance(20_000_000)
    markers = {(m.ns, m.id): m for m in VehicleMarkers(sim).message((1, 0), sim, surface_z=2.0).markers}
    assert markers[("maarco/console", 0)].scale.x == pytest.approx(2 * model.params.a_cc)
    assert markers[("maarco/fill", 0)].scale.z == pytest.approx(1e-3)  # emptied
    assert markers[("maarco/fill", 1)].scale.z == pytest.approx(0.5 * model.params.l_hd)  # half full
    left_arrow = markers[("maarco/thrust", 0)]
    assert left_arrow.points[1].x > 0 > markers[("maarco/thrust", 1)].points[1].x
    surface = markers[("maarco/surface", 0)]
    assert surface.action == surface.ADD and surface.pose.position.z == 2.0 and surface.header.frame_id == "odom"
    deep = Simulator(model, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]), 0)
    far = {(m.ns, m.id): m for m in VehicleMarkers(deep).message((1, 0), deep, surface_z=2.0).markers}
    assert far[("maarco/surface", 0)].action == far[("maarco/surface", 0)].DELETE


def test_markers_built_once_and_updated_are_those_built_afresh() -> None:
    """The publisher's one VehicleMarkers, stepped from the surface down, is field for field the
    markers built afresh at each step (as serialized and read back: CDR's padding bytes are not
    written, so the bytes themselves may differ where no field is)."""
    model = VehicleModel()
    sim = Simulator(model, [0.0, 0.0, 1.8, 0.0, 0.0, 0.0], 0)
    kept = VehicleMarkers(sim)
    for k, command in enumerate(([2.0, -1.0, 4.0, 0.0], [-0.5, 0.3, -4.9, 1.0], [0.0, 0.0, -4.9, -4.9])):
        sim.command(command)
        for _ in range(50 * (k + 1)):
            sim.advance(20_000_000)
        stamp = (k + 1, 500)
        kept_bytes = serialize_message(kept.message(stamp, sim, 2.0))
        fresh_bytes = serialize_message(VehicleMarkers(sim).message(stamp, sim, 2.0))
        assert deserialize_message(kept_bytes, MarkerArray) == deserialize_message(fresh_bytes, MarkerArray)
