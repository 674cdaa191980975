"""World files (maarco_sim.world_file, docs/terrain.md): read into the model's terrain, a bad one
one error naming the key and its line; sim_node's `world` parameter builds the ground from it."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from maarco_ros.parameter_table import ParameterError
from maarco_sim.model.terrain import MATERIALS, ContactPlane, IceSheet
from maarco_sim.settings import realism_settings
from maarco_sim.sim_config import SimConfig
from maarco_sim.world_file import WorldFileError, load_world, read_world

BEACH = """\
ground:
  plane: {z0: -0.5, slope: [0.15, 0]}
  material: wet_snow
materials:
  wet_snow: {n: 1.44, k_c: 10.55, k_phi: 66.08, cohesion: 6, friction_angle: 20.7,
             shear_modulus: 0.04, sliding_friction: 0.1}
  lake_ice: {rigid: true, sliding_friction: 0.03, blade_bite: 0.1}
"""


def test_a_world_gives_its_plane_and_its_material_in_si_units() -> None:
    world = read_world(BEACH)
    assert world.plane.z0 == -0.5 and world.plane.slope == (0.15, 0.0)
    assert world.plane.height(2.0, 5.0) == pytest.approx(-0.2)
    snow = world.material
    assert (snow.n, snow.k_c, snow.k_phi, snow.cohesion) == pytest.approx((1.44, 10550.0, 66080.0, 6000.0))
    assert snow.friction_angle == pytest.approx(math.radians(20.7)) and not snow.rigid
    level = read_world("ground: {plane: {z0: 1}, material: ice}")
    assert level.plane.slope == (0.0, 0.0) and level.material == MATERIALS["ice"]


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("ground: {plane: {z0: 0}, material: sandy_loam}\nwater: {surface_z: 0}\n", 2, "water: unknown key"),
        ("ground:\n  plane: {z0: 0}\n  material: mud\n", 3, "unknown material 'mud'"),
        ("ground:\n  plane: {z0: 0, slope: [0.1]}\n  material: clay\n", 2, "expected a list of 2 numbers"),
        ("ground:\n  plane: {z0: low}\n  material: clay\n", 2, "expected a number"),
        ("ground:\n  plane: {z0: 0}\n", 2, "ground.material: missing"),
        ("materials: {}\n", None, "ground: missing"),
        ("ground: {plane: {}, material: m}\nmaterials:\n  m: {n: 1, k_c: -1, k_phi: 1}\n", 3, "k_c"),
        ("ground: {plane: {}, material: m}\nmaterials:\n  m: {n: 1, stickiness: 2}\n", 3, "expected one of"),
        ("ground: [\n", 2, "not valid YAML"),
        ("ground: {plane: {}, material: clay}\nice: {thickness: 1}\n", 2, "not both"),
        ("ice: {material: ice}\n", 1, "ice.thickness: missing"),
        ("ice: {thickness: -0.2}\n", 1, "must be above 0"),
        ("ice: {thickness: 1, leads: {centre: [0, 0]}}\n", 1, "expected a list"),
        ("ice:\n  thickness: 1\n  leads:\n    - {centre: [0, 0], radius: 0}\n", 4, "ice.leads[0].radius"),
        ("ice:\n  thickness: 1\n  leads:\n    - {radius: 1}\n", 4, "centre: missing"),
        ("ice: {thickness: 1, material: slush}\n", 1, "unknown material 'slush'"),
        ("ice: {thickness: 1, leads: [" + ", ".join(["{centre: [0, 0], radius: 1}"] * 9) + "]}\n", 1, "at most 8"),
        ("ice:\n  thickness: 1\n  edge_width: -0.1\n", 3, "ice.edge_width: must be 0 or more"),
        ("ice:\n  thickness: 1\n  snow: powder\n", 3, "ice.snow: unknown material 'powder'"),
        ("ground:\n  material: clay\n", 2, "plane or heightmap"),
        (
            "ground:\n  plane: {}\n  material: clay\n  regions: [{polygon: [[0, 0], [1, 0]], material: snow}]\n",
            4,
            "3 to 8 vertices",
        ),
        (
            "ground:\n  plane: {}\n  material: clay\n  regions:\n"
            "    - {polygon: [[0, 0], [1, 0], [1, 1]], material: mud}\n",
            5,
            "regions[0].material: unknown material 'mud'",
        ),
        ("ground:\n  plane: {}\n  material: clay\n  regions: {polygon: []}\n", 4, "expected a list"),
        ("ground:\n  plane: {}\n  heightmap: {}\n  material: clay\n", 2, "plane or heightmap"),
        ("ground:\n  heightmap: {origin: [0, 0], spacing: 1}\n  material: clay\n", 2, "one of heights and file"),
        ("ground:\n  heightmap: {origin: [0, 0], spacing: 1, file: dem.tif}\n  material: clay\n", 2, ".csv or .npy"),
        ("ground:\n  heightmap: {origin: [0, 0], spacing: 1, file: none.csv}\n  material: clay\n", 2, "cannot read"),
        (
            "ground:\n  heightmap: {origin: [0, 0], spacing: 1, heights: [[0, 1], [0]]}\n  material: clay\n",
            2,
            "rows of one length",
        ),
        (
            "ground:\n  heightmap:\n    origin: [0, 0]\n    spacing: 1\n"
            "    heights:\n      - [0, 1]\n      - [0, high]\n  material: clay\n",
            7,
            "heights[1][1]: expected a number",
        ),
        (
            "ground:\n  heightmap: {origin: [0, 0], spacing: 0, heights: [[0, 1], [0, 1]]}\n  material: clay\n",
            2,
            "spacing must be above 0",
        ),
        ("ice:\n  thickness: 1\n  leads: [{centre: [0, 0], radius: 0.5}]\n  edge_width: 0.5\n", 4, "lead 0's radius"),
    ],
)
def test_a_bad_world_is_one_error_naming_the_key_and_its_line(text: str, line: int | None, words: str) -> None:
    with pytest.raises(WorldFileError) as error:
        read_world(text, "mine.yaml")
    message = str(error.value)
    assert message.startswith(f"mine.yaml, line {line}:" if line else "mine.yaml") and words in message


def test_a_missing_world_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(WorldFileError, match="cannot read"):
        load_world(tmp_path / "nowhere.yaml")


def test_sim_nodes_world_parameter_builds_the_ground_and_needs_the_screws(tmp_path: Path) -> None:
    world = tmp_path / "beach.yaml"
    world.write_text(BEACH)
    ground = realism_settings(SimConfig.from_values({"preset": "realistic", "world": str(world)})).ground
    assert ground is not None and ground.plane.slope == (0.15, 0.0) and ground.material.name == "wet_snow"
    assert ground.contact.normal_damping == SimConfig().ground_normal_damping
    assert realism_settings(SimConfig.from_values({"preset": "realistic"})).ground is None
    with pytest.raises(ParameterError, match="needs screw_drives"):
        realism_settings(SimConfig.from_values({"world": str(world)}))
    (tmp_path / "bad.yaml").write_text("ground: {plane: {z0: 0}, material: mud}\n")
    with pytest.raises(ParameterError, match=r"bad\.yaml, line 1: ground\.material"):
        realism_settings(SimConfig.from_values({"preset": "realistic", "world": str(tmp_path / "bad.yaml")}))


ARCTIC = """\
ice:
  thickness: 0.6
  leads:
    - {centre: [3.0, 0.0], radius: 1.5}
    - {centre: [-4.0, 2.0], radius: 0.5}
"""


def test_an_ice_sheet_floats_on_sim_nodes_water_with_its_leads(tmp_path: Path) -> None:
    world = read_world(ARCTIC)
    assert world.sheet is not None and world.sheet.thickness == 0.6 and world.sheet.density == 917.0
    assert world.material == MATERIALS["ice"] and [lead.radius for lead in world.sheet.leads] == [1.5, 0.5]
    path = tmp_path / "arctic.yaml"
    path.write_text(ARCTIC)
    config = SimConfig.from_values({"preset": "realistic", "world": str(path), "surface_z": 2.0})
    ground = realism_settings(config).ground
    assert ground is not None and ground.sheet is not None
    sheet, rho = ground.sheet, config.vehicle.rho
    assert sheet.top == pytest.approx(2.0 + 0.6 * (1.0 - 917.0 / rho)) and sheet.underside == pytest.approx(
        2.0 - 0.6 * 917.0 / rho
    )
    assert sheet.top - sheet.underside == pytest.approx(0.6)
    assert sheet.in_lead(3.0, 1.4) and not sheet.in_lead(3.0, 1.6) and sheet.in_lead(-4.2, 2.2)
    above, below = (
        ground.contact_plane(sheet.top + 0.1, 0.0, 0.0),
        ground.contact_plane(sheet.underside - 0.1, 0.0, 0.0),
    )
    assert above is not None and above.g == (0.0, 0.0, 1.0) and above.height((0.0, 0.0, sheet.top)) == 0.0
    assert below is not None and below.g == (0.0, 0.0, -1.0) and below.height((0.0, 0.0, sheet.underside)) == 0.0
    assert ground.seen_from_above.z0 == sheet.top


def test_a_leads_edge_slopes_from_the_tops_rim_down_to_the_undersides() -> None:
    """edge_width w: the top ends at the lead's radius r and falls as a cone to the underside at
    r - w, where the open water through the sheet begins; on that cone a contact meets its tangent
    plane, tilted toward the lead's centre. Without an edge both faces end at r."""
    world = read_world(ARCTIC + "  edge_width: 0.4\n")
    assert world.sheet is not None and world.sheet.edge_width == 0.4
    sheet = IceSheet(0.6, 2.0, 1025.0, world.sheet.leads, edge_width=0.4)
    top, underside = sheet.top, sheet.underside
    assert sheet.contact_plane(True, 3.0 + 1.6, 0.0) == ContactPlane((0.0, 0.0, 1.0), (0.0, 0.0, top))
    assert sheet.contact_plane(True, 3.0 + 1.05, 0.0) is None and sheet.contact_plane(False, 3.0 + 1.05, 0.0) is None
    assert sheet.contact_plane(False, 3.0 + 1.2, 0.0) == ContactPlane((0.0, 0.0, -1.0), (0.0, 0.0, underside))
    for angle in (0.0, 2.0):  # on the edge, two azimuths
        ex, ey = math.cos(angle), math.sin(angle)
        plane = sheet.contact_plane(True, 3.0 + 1.3 * ex, 1.3 * ey)
        assert plane is not None
        tip, rim = (3.0 + 1.1 * ex, 1.1 * ey, underside), (3.0 + 1.5 * ex, 1.5 * ey, top)
        assert plane.height(tip) == pytest.approx(0.0, abs=1e-12) and plane.height(rim) == pytest.approx(0.0, abs=1e-12)
        g = np.array(plane.g)
        assert np.linalg.norm(g) == pytest.approx(1.0) and g[2] > 0.0
        assert g[:2] @ [ex, ey] < 0.0 and abs(g[:2] @ [-ey, ex]) < 1e-12  # tilted toward the lead's centre
        assert math.atan2(math.hypot(*g[:2]), g[2]) == pytest.approx(math.atan(0.6 / 0.4))
    square = IceSheet(0.6, 2.0, 1025.0, world.sheet.leads)
    assert square.contact_plane(True, 3.0 + 1.45, 0.0) is None and square.contact_plane(False, 3.0 + 1.45, 0.0) is None
    with pytest.raises(ValueError, match="less than every lead's radius"):
        IceSheet(0.6, 2.0, 1025.0, world.sheet.leads, edge_width=0.5)


def test_snow_on_an_ice_sheet_is_its_tops_material_and_the_ice_its_undersides(tmp_path: Path) -> None:
    world = read_world(ARCTIC + "  snow: snow\n")
    assert world.material == MATERIALS["snow"] and world.underside_material == MATERIALS["ice"]
    path = tmp_path / "snowy.yaml"
    path.write_text(ARCTIC + "  snow: snow\n")
    ground = realism_settings(SimConfig.from_values({"preset": "realistic", "world": str(path)})).ground
    assert ground is not None and ground.material == MATERIALS["snow"] and ground.underside == MATERIALS["ice"]
    assert read_world(ARCTIC).underside_material is None  # bare ice: both faces its material


def test_a_height_map_is_bilinear_between_its_samples_and_level_beyond_its_edge(tmp_path: Path) -> None:
    text = (
        "ground:\n  heightmap: {origin: [1, 2], spacing: 0.5, heights: [[0, 0.1, 0.4], [0.2, 0.3, 0.2]]}\n"
        "  material: snow\n"
    )
    world = read_world(text)
    shape = world.heightmap
    assert shape is not None and shape.shape == (3, 2) and world.material == MATERIALS["snow"]
    assert shape.height(1.5, 2.5) == 0.3 and shape.height(2.0, 2.0) == 0.4  # its samples
    h, sx, sy = shape.sample(1.25, 2.25)  # the first cell's middle: the mean of its corners
    assert h == pytest.approx((0.0 + 0.1 + 0.2 + 0.3) / 4) and sx == pytest.approx(0.2) and sy == pytest.approx(0.4)
    assert shape.sample(0.0, 2.25) == (0.1, 0.0, pytest.approx(0.4))  # beyond x's edge: level along x
    assert shape.sample(5.0, 9.0) == (0.2, 0.0, 0.0)  # beyond the corner: its height
    plane = shape.contact_plane(1.25, 2.25)
    assert plane.height((1.25, 2.25, h)) == 0.0 and np.linalg.norm(plane.g) == pytest.approx(1.0)
    seen = shape.local(1.25, 2.25)
    assert seen.height(1.25, 2.25) == pytest.approx(h) and seen.slope == (sx, sy)
    path = tmp_path / "hills.yaml"
    path.write_text(text)
    ground = realism_settings(SimConfig.from_values({"preset": "realistic", "world": str(path)})).ground
    assert ground is not None and ground.heightmap == shape and ground.faces() == [shape]


def test_a_height_maps_heights_may_be_a_csv_or_npy_file_beside_the_world_file(tmp_path: Path) -> None:
    heights = np.array([[0.0, 0.1, 0.4], [0.2, 0.3, 0.2]])
    np.savetxt(tmp_path / "dem.csv", heights, delimiter=",")
    np.save(tmp_path / "dem.npy", heights)
    inline = read_world(
        "ground:\n  heightmap: {origin: [1, 2], spacing: 0.5, heights: [[0, 0.1, 0.4], [0.2, 0.3, 0.2]]}\n"
        "  material: snow\n"
    )
    for name in ("dem.csv", "dem.npy"):
        path = tmp_path / f"{name}.yaml"
        path.write_text(f"ground:\n  heightmap: {{origin: [1, 2], spacing: 0.5, file: {name}}}\n  material: snow\n")
        assert load_world(path).heightmap == inline.heightmap
    (tmp_path / "flat.npy").write_bytes(b"")
    (tmp_path / "bad.yaml").write_text(
        "ground:\n  heightmap: {origin: [1, 2], spacing: 0.5, file: flat.npy}\n  material: snow\n"
    )
    with pytest.raises(WorldFileError, match=re.escape("line 2: ground.heightmap.file: cannot read")):
        load_world(tmp_path / "bad.yaml")
    np.save(tmp_path / "line.npy", np.zeros(4))
    (tmp_path / "line.yaml").write_text(
        "ground:\n  heightmap: {origin: [1, 2], spacing: 0.5, file: line.npy}\n  material: snow\n"
    )
    with pytest.raises(WorldFileError, match="expected a 2-D array"):
        load_world(tmp_path / "line.yaml")


def test_a_grounds_regions_are_patches_of_other_materials(tmp_path: Path) -> None:
    text = (
        "ground:\n  plane: {z0: 0}\n  material: sandy_loam\n  regions:\n"
        "    - {polygon: [[0, 0], [4, 0], [4, 2], [0, 2]], material: snow}\n"
        "    - {polygon: [[1, 1], [2, 1], [1.5, 3]], material: ice}\n"
    )
    world = read_world(text)
    assert [region.material.name for region in world.regions] == ["snow", "ice"]
    path = tmp_path / "patches.yaml"
    path.write_text(text)
    ground = realism_settings(SimConfig.from_values({"preset": "realistic", "world": str(path)})).ground
    assert ground is not None and ground.regions == world.regions
    assert ground.material_at(0.0, 3.0, 1.0).name == "snow" and ground.material_at(0.0, 5.0, 1.0).name == "sandy_loam"
    assert ground.material_at(0.0, 1.5, 1.5).name == "snow"  # the first region that holds it
    assert ground.material_at(0.0, 1.5, 2.5).name == "ice" and ground.material_at(0.0, 1.1, 2.5).name == "sandy_loam"
