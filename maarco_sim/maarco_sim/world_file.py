"""World files (docs/terrain.md, World files): the ground MAARCO drives on, as YAML users write,
read into the model's terrain types, ROS-free. The water is sim_node's (`surface`, `surface_z`).

    ground:
      plane: {z0: -0.5, slope: [0.15, 0]}   # z = z0 + s_x x + s_y y of odom [m]; slope optional (level)
      material: sandy_loam                   # dry_sand, sandy_loam, clay, snow, ice, or one of `materials`

or, in place of `plane`, a height map (bilinear between its samples, level beyond its edge):

      heightmap: {origin: [-2, -2], spacing: 0.5, heights: [[0, 0.1, ...], ...]}  # rows along y [m]
      heightmap: {origin: [-2, -2], spacing: 0.5, file: dem.csv}   # or the heights in a .csv or .npy file

and, on either, patches of other materials (the first that holds a point):

      regions: [{polygon: [[2, -1], [6, -1], [6, 1], [2, 1]], material: snow}]   # (x, y) of odom [m]

or, instead of `ground`, a sheet of ice floating on the water (its top and underside the ground):

    ice:
      thickness: 0.5                         # [m]
      material: ice                          # optional (ice): its underside's, and its top's without snow
      snow: snow                             # optional: the top covered with this material
      density: 917                           # optional, [kg/m^3]
      leads: [{centre: [3.0, 0.0], radius: 1.5}]   # optional: circles of open water, (x, y) of odom [m]
      edge_width: 0.3                        # optional (0): a lead's edge slopes down this far in [m]
    materials:                               # optional: your own, in Wong's units
      wet_snow: {n: 1.44, k_c: 10.55, k_phi: 66.08, cohesion: 6, friction_angle: 20.7,
                 shear_modulus: 0.04, sliding_friction: 0.1}
      lake_ice: {rigid: true, sliding_friction: 0.03, blade_bite: 0.1, shear_modulus: 0.001}

k_c [kN/m^(n+1)], k_phi [kN/m^(n+2)], cohesion [kPa], friction_angle [deg], shear_modulus K [m];
the friction coefficients are plain numbers. A bad file raises WorldFileError naming the key,
with the line.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from maarco_ros.yaml_document import DocumentReader, read_document, read_text
from maarco_sim.model.ground_layout import MAX_LEADS, MAX_REGIONS
from maarco_sim.model.terrain import MATERIALS, GroundPlane, HeightMap, Lead, Material, Region

TOP_KEYS = {"ground", "ice", "materials"}
GROUND_KEYS = {"plane", "heightmap", "material", "regions"}
REGION_KEYS = {"polygon", "material"}
HEIGHTMAP_KEYS = {"origin", "spacing", "heights", "file"}
PLANE_KEYS = {"z0", "slope"}
ICE_KEYS = {"thickness", "material", "snow", "density", "leads", "edge_width"}
LEAD_KEYS = {"centre", "radius"}
# a material's keys and the factor from the file's units to SI
MATERIAL_UNITS = {
    "n": 1.0,
    "k_c": 1e3,
    "k_phi": 1e3,
    "cohesion": 1e3,
    "friction_angle": math.pi / 180.0,
    "shear_modulus": 1.0,
    "sliding_friction": 1.0,
    "blade_bite": 1.0,
}


class WorldFileError(ValueError):
    """A world file that cannot be used; the message names the file, the key and the line."""


@dataclasses.dataclass(frozen=True)
class SheetSpec:
    """A world file's ice sheet, as written (terrain.IceSheet places it on sim_node's water)."""

    thickness: float  # [m]
    density: float  # [kg/m^3]
    leads: tuple[Lead, ...]
    edge_width: float = 0.0  # [m]


@dataclasses.dataclass(frozen=True)
class World:
    """The ground of a world file: its plane and its material, or an ice sheet (`sheet`, the plane
    unused; `material` its top's, and its underside's unless `underside_material`: snow on ice)."""

    plane: GroundPlane
    material: Material
    sheet: SheetSpec | None = None
    underside_material: Material | None = None  # an ice sheet's ice under snow on its top (`material`)
    heightmap: HeightMap | None = None  # the ground's shape, in place of `plane`
    regions: tuple[Region, ...] = ()  # patches of the ground of other materials
    materials: Mapping[str, Material] = dataclasses.field(
        default_factory=lambda: MATERIALS
    )  # the built-ins and its own


def _material(r: DocumentReader, name: str, raw: Any) -> Material:
    path = ("materials", name)
    spec = r.mapping(raw, path, {*MATERIAL_UNITS, "rigid"})
    rigid = spec.get("rigid", False)
    if not isinstance(rigid, bool):
        raise r.fail((*path, "rigid"), f"expected true or false, got {rigid!r}")
    values = {key: r.number(spec[key], (*path, key)) * unit for key, unit in MATERIAL_UNITS.items() if key in spec}
    try:
        return Material(name, rigid=rigid, **values)
    except ValueError as error:
        raise r.fail(path, str(error)) from None


def read_world(text: str, source: str = "<world>", base: Path | None = None) -> World:
    """The world of a YAML document; WorldFileError naming the key and line if it is bad. A height
    map's `file` is relative to `base` (load_world: the world file's folder)."""
    document = read_document(text, source, WorldFileError)
    r = document.reader
    data = r.mapping(document.data, (), TOP_KEYS)
    if "ground" not in data and "ice" not in data:
        raise r.fail(("ground",), "missing (required; or an ice sheet, ice)")
    if "ground" in data and "ice" in data:
        raise r.fail(("ice",), "a world has a ground or an ice sheet, not both")
    materials = dict(MATERIALS)
    for name, raw in r.mapping(data.get("materials", {}), ("materials",), set(data.get("materials") or {})).items():
        materials[str(name)] = _material(r, str(name), raw)
    if "ice" in data:
        return _ice_world(r, data["ice"], materials)
    ground = r.mapping(data["ground"], ("ground",), GROUND_KEYS)
    if "material" not in ground:
        raise r.fail(("ground", "material"), "missing (required)")
    if ("plane" in ground) == ("heightmap" in ground):
        raise r.fail(("ground",), "expected its shape, plane or heightmap (one of them)")
    name = ground["material"]
    if name not in materials:
        raise r.fail(("ground", "material"), f"unknown material {name!r}; known: {', '.join(sorted(materials))}")
    regions = _regions(r, ground.get("regions", []), materials)
    if "heightmap" in ground:
        heightmap = _heightmap(r, ground["heightmap"], base)
        return World(GroundPlane(), materials[name], heightmap=heightmap, regions=regions, materials=materials)
    plane = r.mapping(ground["plane"], ("ground", "plane"), PLANE_KEYS)
    z0 = r.number(plane.get("z0", 0.0), ("ground", "plane", "z0"))
    slope = r.numbers(plane.get("slope", [0.0, 0.0]), ("ground", "plane", "slope"), 2)
    return World(GroundPlane(z0, (slope[0], slope[1])), materials[name], regions=regions, materials=materials)


def _records(
    r: DocumentReader, raw: Any, path: tuple[str, ...], keys: set[str], most: int, form: str
) -> list[tuple[tuple[Any, ...], dict[str, Any]]]:
    """The mappings of the list at `path` (at most `most`, each with every one of `keys`; `form`
    shows one in an error), each with its own path."""
    if not isinstance(raw, list):
        raise r.fail(path, f"expected a list of {form}, got {raw!r}")
    if len(raw) > most:
        raise r.fail(path, f"at most {most} {path[-1]}, got {len(raw)}")
    records = []
    for k, item in enumerate(raw):
        spec = r.mapping(item, (*path, k), keys)
        for key in sorted(keys):
            if key not in spec:
                raise r.fail((*path, k, key), "missing (required)")
        records.append(((*path, k), spec))
    return records


def _regions(r: DocumentReader, raw: Any, materials: dict[str, Material]) -> tuple[Region, ...]:
    regions = []
    form = "{polygon: [[x, y], ...], material: m}"
    for path, spec in _records(r, raw, ("ground", "regions"), REGION_KEYS, MAX_REGIONS, form):
        vertices = spec["polygon"]
        if not isinstance(vertices, list):
            raise r.fail((*path, "polygon"), f"expected a list of [x, y], got {vertices!r}")
        polygon = tuple(r.numbers(vertex, (*path, "polygon", i), 2) for i, vertex in enumerate(vertices))
        name = spec["material"]
        if name not in materials:
            raise r.fail((*path, "material"), f"unknown material {name!r}; known: {', '.join(sorted(materials))}")
        try:
            regions.append(Region(tuple((v[0], v[1]) for v in polygon), materials[name]))
        except ValueError as error:  # (terrain.Region's own check, with this file's line)
            raise r.fail((*path, "polygon"), str(error)) from None
    return tuple(regions)


def _heightmap(r: DocumentReader, raw: Any, base: Path | None) -> HeightMap:
    path = ("ground", "heightmap")
    spec = r.mapping(raw, path, HEIGHTMAP_KEYS)
    for key in ("origin", "spacing"):
        if key not in spec:
            raise r.fail((*path, key), "missing (required)")
    if ("heights" in spec) == ("file" in spec):
        raise r.fail(path, "expected its heights, or a file of them (one of heights and file)")
    origin = r.numbers(spec["origin"], (*path, "origin"), 2)
    spacing = r.number(spec["spacing"], (*path, "spacing"))
    if "file" in spec:
        heights = _heights_file(r, spec["file"], base)
    else:
        rows = spec["heights"]
        if not isinstance(rows, list) or not rows or not all(isinstance(row, list) for row in rows):
            raise r.fail((*path, "heights"), f"expected a list of rows (lists of heights along x), got {rows!r}")
        heights = tuple(
            tuple(r.number(h, (*path, "heights", j, i)) for i, h in enumerate(row)) for j, row in enumerate(rows)
        )
    try:
        return HeightMap((origin[0], origin[1]), spacing, heights)
    except ValueError as error:  # (terrain.HeightMap's own check, with this file's line)
        raise r.fail(path, str(error)) from None


def _heights_file(r: DocumentReader, value: Any, base: Path | None) -> tuple[tuple[float, ...], ...]:
    """The heights [m] of a .csv (a row per y, comma-separated along x) or a .npy (a 2-D array,
    [y, x]) file, relative to `base`."""
    path = ("ground", "heightmap", "file")
    if not isinstance(value, str) or Path(value).suffix not in (".csv", ".npy"):
        raise r.fail(path, f"expected a .csv or .npy file's path, got {value!r}")
    file = Path(value) if Path(value).is_absolute() or base is None else base / value
    try:
        array = np.load(file, allow_pickle=False) if file.suffix == ".npy" else np.loadtxt(file, delimiter=",", ndmin=2)
    except (OSError, ValueError, EOFError) as error:  # (missing, not numbers, cut short)
        raise r.fail(path, f"cannot read {file}: {error}") from None
    if array.ndim != 2 or not np.issubdtype(array.dtype, np.number):
        raise r.fail(path, f"{file}: expected a 2-D array of heights, got shape {array.shape} of {array.dtype}")
    return tuple(tuple(float(h) for h in row) for row in array)


def _ice_world(r: DocumentReader, raw: Any, materials: dict[str, Material]) -> World:
    ice = r.mapping(raw, ("ice",), ICE_KEYS)
    if "thickness" not in ice:
        raise r.fail(("ice", "thickness"), "missing (required)")
    thickness = r.number(ice["thickness"], ("ice", "thickness"))
    density = r.number(ice.get("density", 917.0), ("ice", "density"))
    if not (thickness > 0.0 and density > 0.0):
        key = "thickness" if thickness <= 0.0 else "density"
        raise r.fail(("ice", key), f"must be above 0, got {ice[key]!r}")
    name = ice.get("material", "ice")
    if name not in materials:
        raise r.fail(("ice", "material"), f"unknown material {name!r}; known: {', '.join(sorted(materials))}")
    leads = []
    form = "{centre: [x, y], radius: r}"
    for path, lead in _records(r, ice.get("leads", []), ("ice", "leads"), LEAD_KEYS, MAX_LEADS, form):
        centre = r.numbers(lead["centre"], (*path, "centre"), 2)
        radius = r.number(lead["radius"], (*path, "radius"))
        try:
            leads.append(Lead((centre[0], centre[1]), radius))
        except ValueError as error:  # (terrain.Lead's own check, with this file's line)
            raise r.fail((*path, "radius"), str(error)) from None
    edge_width = r.number(ice.get("edge_width", 0.0), ("ice", "edge_width"))
    if edge_width < 0.0:
        raise r.fail(("ice", "edge_width"), f"must be 0 or more, got {ice['edge_width']!r}")
    for k, placed in enumerate(leads):
        if edge_width >= placed.radius:
            raise r.fail(("ice", "edge_width"), f"{edge_width} m is not less than lead {k}'s radius {placed.radius} m")
    sheet = SheetSpec(thickness, density, tuple(leads), edge_width)
    if "snow" not in ice:
        return World(GroundPlane(), materials[name], sheet, materials=materials)
    snow = ice["snow"]
    if snow not in materials:
        raise r.fail(("ice", "snow"), f"unknown material {snow!r}; known: {', '.join(sorted(materials))}")
    return World(GroundPlane(), materials[snow], sheet, materials[name], materials=materials)


def load_world(path: str | Path) -> World:
    """The world of a file; WorldFileError if it is missing or bad."""
    file = Path(path)
    return read_world(read_text(file, WorldFileError), str(file), file.parent)
