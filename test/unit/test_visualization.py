"""The URDF and the markers (no DDS): the URDF's links and joints are /tf_static's frames under the
body; the markers draw the console, the drives with their fill, the thrust and the surface."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from geometry_msgs.msg import Point
from rclpy.serialization import deserialize_message, serialize_message
from visualization_msgs.msg import Marker, MarkerArray

from maarco_ros.wire import MarkerFields
from maarco_sim.frames import SENSORS, static_transforms
from maarco_sim.markers import HEIGHTMAP_VIEW, LEAD_COLOUR, MATERIAL_COLOURS, TERRAIN_SIZE, WORLD_REPEAT, VehicleMarkers
from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.terrain import MATERIALS, GroundPlane, GroundSettings, HeightMap, IceSheet, Lead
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
    markers = {(m.ns, m.id): m for m in _markers(VehicleMarkers(sim).serialized((1, 0), sim, surface_z=2.0))}
    assert markers[("maarco/console", 0)].scale.x == pytest.approx(2 * model.params.a_cc)
    assert markers[("maarco/fill", 0)].scale.z == pytest.approx(1e-3)  # emptied
    assert markers[("maarco/fill", 1)].scale.z == pytest.approx(0.5 * model.params.l_hd)  # half full
    left_arrow = markers[("maarco/thrust", 0)]
    assert left_arrow.points[1].x > 0 > markers[("maarco/thrust", 1)].points[1].x
    surface = markers[("maarco/surface", 0)]
    assert surface.action == surface.ADD and surface.pose.position.z == 2.0 and surface.header.frame_id == "odom"
    deep = Simulator(model, np.array([0.0, 0.0, -3.0, 0.0, 0.0, 0.0]), 0)
    far = {(m.ns, m.id): m for m in _markers(VehicleMarkers(deep).serialized((1, 0), deep, surface_z=2.0))}
    assert far[("maarco/surface", 0)].action == far[("maarco/surface", 0)].DELETE


def _markers(data: bytes) -> list[Marker]:
    markers: list[Marker] = deserialize_message(data, MarkerArray).markers
    return markers


def _as_rclpy(stamp: tuple[int, int], fields: MarkerFields) -> Marker:
    """The same marker built as an rclpy message, field by field."""
    marker = Marker()
    marker.header.stamp.sec, marker.header.stamp.nanosec = stamp
    marker.header.frame_id, marker.ns, marker.id, marker.type = fields.frame_id, fields.ns, fields.id, fields.type
    marker.action, marker.frame_locked, marker.text = fields.action, fields.frame_locked, fields.text
    marker.pose.position.x, marker.pose.position.y, marker.pose.position.z = fields.position
    o = marker.pose.orientation
    o.x, o.y, o.z, o.w = fields.orientation_xyzw
    marker.scale.x, marker.scale.y, marker.scale.z = fields.scale
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = fields.rgba
    marker.points = [Point(x=x, y=y, z=z) for x, y, z in fields.points]
    return marker


def test_the_codecs_markers_are_rclpys_as_the_vehicle_moves() -> None:
    """The one VehicleMarkers of a publisher, stepped from the surface down (the labels' lengths
    change, the surface comes and goes), read back by rclpy as the same markers built by rclpy."""
    model = VehicleModel()
    sim = Simulator(model, [0.0, 0.0, 1.8, 0.0, 0.0, 0.0], 0)
    kept = VehicleMarkers(sim)
    for k, command in enumerate(([2.0, -1.0, 4.0, 0.0], [-0.5, 10.0, -4.9, 1.0], [0.0, 0.0, -4.9, -4.9])):
        sim.command(command)
        for _ in range(50 * (k + 1)):
            sim.advance(20_000_000)
        stamp = (k + 1, 500)
        got = deserialize_message(kept.serialized(stamp, sim, 2.0), MarkerArray)
        built = MarkerArray(markers=[_as_rclpy(stamp, m) for m in kept.markers])
        assert got == deserialize_message(serialize_message(built), MarkerArray)  # (the colours as float32)
        assert len(got.markers) == 8 and got.markers[3].text == kept.arrows[0].text != ""


@pytest.mark.parametrize("material", ["snow", "ice", "dry_sand"])
def test_on_a_world_the_markers_draw_the_ground_under_the_vehicle_in_its_materials_colour(material: str) -> None:
    """Two triangles of the ground plane, TERRAIN_SIZE wide, centred on the grid point nearest the
    vehicle (they move in steps of TERRAIN_GRID), their corners on the plane."""
    plane = GroundPlane(-0.5, (0.15, -0.05))
    realism = RealismSettings(screws=ScrewSettings(), ground=GroundSettings(plane, MATERIALS[material]))
    sim = Simulator(VehicleModel(), [2.9, -1.2, 0.0, 0.0, 0.0, 0.0], 0, realism=realism)
    drawn = VehicleMarkers(sim)
    terrain = {(m.ns, m.id): m for m in _markers(drawn.serialized((1, 0), sim, surface_z=5.0))}[("maarco/terrain", 0)]
    assert terrain.type == Marker.TRIANGLE_LIST and terrain.header.frame_id == "odom" and len(terrain.points) == 6
    assert (terrain.color.r, terrain.color.g, terrain.color.b) == pytest.approx(MATERIAL_COLOURS[material][:3])
    corners = np.array([[p.x, p.y, p.z] for p in terrain.points])
    assert corners[:, 2] == pytest.approx([plane.height(px, py) for px, py, _ in corners], abs=1e-12)
    assert corners[:, :2].min(axis=0) == pytest.approx(np.array([2.0, -2.0]) - TERRAIN_SIZE / 2)
    assert corners[:, :2].max(axis=0) == pytest.approx(np.array([2.0, -2.0]) + TERRAIN_SIZE / 2)
    a, b, c = corners[:3]
    assert np.cross(b - a, c - a)[2] > 0.0  # its face up


def test_an_ice_sheet_is_drawn_as_its_slab_with_its_leads_through_it() -> None:
    """The slab from the underside to the top, TERRAIN_SIZE square on the vehicle's grid point, in
    the ice's colour; a lead whose open water (inside its edge) reaches into the square a disc
    of it through the slab, the others deleted."""
    leads = (Lead((3.0, 0.5), 1.7), Lead((40.0, 0.0), 1.2), Lead((7.0, 7.0), 1.2))
    sheet = IceSheet(0.6, 0.0, 1025.0, leads, edge_width=0.2)  # the open water inside the edge: 1.5, 1, 1 m
    realism = RealismSettings(screws=ScrewSettings(), ground=GroundSettings(material=MATERIALS["ice"], sheet=sheet))
    sim = Simulator(VehicleModel(), [0.4, 0.3, -0.8, np.pi, 0.0, 0.0], 0, realism=realism)
    markers = {(m.ns, m.id): m for m in _markers(VehicleMarkers(sim).serialized((1, 0), sim, surface_z=0.0))}
    assert ("maarco/terrain", 0) not in markers
    slab = markers[("maarco/ice", 0)]
    mid = 0.5 * (sheet.top + sheet.underside)
    assert slab.type == Marker.CUBE and slab.header.frame_id == "odom" and not slab.frame_locked
    assert [slab.pose.position.x, slab.pose.position.y, slab.pose.position.z] == pytest.approx([0.0, 0.0, mid])
    assert [slab.scale.x, slab.scale.y, slab.scale.z] == pytest.approx([TERRAIN_SIZE, TERRAIN_SIZE, 0.6])
    assert (slab.color.r, slab.color.g, slab.color.b) == pytest.approx(MATERIAL_COLOURS["ice"][:3])
    assert 0.0 < slab.color.a < 1.0  # see-through: the vehicle under it stays in view
    lead, far, corner = (markers[("maarco/leads", k)] for k in range(3))
    assert lead.type == Marker.CYLINDER and lead.action == Marker.ADD
    assert [lead.pose.position.x, lead.pose.position.y, lead.pose.position.z] == pytest.approx([3.0, 0.5, mid])
    assert lead.scale.x == lead.scale.y == pytest.approx(3.0) and lead.scale.z > 0.6
    assert (lead.color.r, lead.color.g, lead.color.b, lead.color.a) == pytest.approx(LEAD_COLOUR)
    assert far.action == Marker.DELETE
    assert corner.action == Marker.DELETE  # its disc misses the square's corner (6, 6) by 0.41 m


def test_a_height_map_is_drawn_as_its_cells_under_the_vehicle_and_the_worlds_markers_once_a_second() -> None:
    """The cells within HEIGHTMAP_VIEW of the vehicle's grid point, two triangles each through
    their samples, face up; the world's markers go in the first array, then every WORLD_REPEAT-th
    (viewers keep a marker until it is replaced) and whenever they move."""
    shape = HeightMap((-10.0, -10.0), 0.5, tuple(tuple(0.01 * i - 0.02 * j for i in range(32)) for j in range(32)))
    realism = RealismSettings(
        screws=ScrewSettings(), ground=GroundSettings(material=MATERIALS["snow"], heightmap=shape)
    )
    sim = Simulator(VehicleModel(), [0.3, -0.2, 0.5, 0.0, 0.0, 0.0], 0, realism=realism)
    drawn = VehicleMarkers(sim)
    arrays = [{(m.ns, m.id): m for m in _markers(drawn.serialized((1, k), sim, surface_z=5.0))} for k in range(12)]
    terrain = arrays[0][("maarco/terrain", 0)]
    cells = round(HEIGHTMAP_VIEW / 0.5)
    assert terrain.type == Marker.TRIANGLE_LIST and len(terrain.points) == 6 * cells * cells
    corners = np.array([[p.x, p.y, p.z] for p in terrain.points])
    assert corners[:, 2] == pytest.approx([shape.height(px, py) for px, py, _ in corners], abs=1e-12)
    assert corners[:, :2].min(axis=0) == pytest.approx([-HEIGHTMAP_VIEW / 2] * 2)
    a, b, c = corners[:3]
    assert np.cross(b - a, c - a)[2] > 0.0
    with_world = [k for k, array in enumerate(arrays) if ("maarco/terrain", 0) in array]
    assert with_world == [0, WORLD_REPEAT]


def test_a_region_is_drawn_as_its_outline_on_the_ground_in_its_materials_colour() -> None:
    from maarco_sim.model.terrain import Region

    plane = GroundPlane(-0.5, (0.1, 0.0))
    patch = Region(((0.0, 0.0), (3.0, 0.0), (3.0, 2.0)), MATERIALS["snow"])
    ground = GroundSettings(plane, MATERIALS["sandy_loam"], regions=(patch,))
    sim = Simulator(
        VehicleModel(),
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        0,
        realism=RealismSettings(screws=ScrewSettings(), ground=ground),
    )
    outline = {(m.ns, m.id): m for m in _markers(VehicleMarkers(sim).serialized((1, 0), sim, surface_z=5.0))}[
        ("maarco/regions", 0)
    ]
    assert outline.type == Marker.LINE_STRIP and len(outline.points) == 4  # closed
    assert (outline.color.r, outline.color.g, outline.color.b) == pytest.approx(MATERIAL_COLOURS["snow"][:3])
    assert [(p.x, p.y) for p in outline.points] == [(0.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.0, 0.0)]
    assert [p.z for p in outline.points] == pytest.approx([plane.height(p.x, p.y) + 0.03 for p in outline.points])


def test_in_the_water_there_is_no_terrain_marker() -> None:
    sim = Simulator(VehicleModel(), [0.0, 0.0, 1.5, 0.0, 0.0, 0.0], 0)
    assert "maarco/terrain" not in {m.ns for m in _markers(VehicleMarkers(sim).serialized((1, 0), sim, 2.0))}
