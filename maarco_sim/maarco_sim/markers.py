"""The vehicle as visualization_msgs/MarkerArray for RViz and Foxglove (the `markers` topic): the
console, the drives with their ballast fill, a thrust arrow per drive, the water surface when
the vehicle is near it, and on a world the ground around it, coloured by its material: a ground's
plane as a square of two triangles (a height map as its cells; a region of another material as
its outline), an ice sheet as a slab from its underside to its top with its leads as discs of
open water through it. The world's markers go in the array when they move and once a second:
RViz and Foxglove keep a marker until it is replaced, and a height map's cells are many. Built
from the simulator's state; the controller adds the reference.
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker, MarkerArray

from maarco_ros.ros_time import Stamp
from maarco_ros.wire import MarkerFields, encode_marker_array
from maarco_sim.frames import DEFAULT_FRAMES, FrameNames
from maarco_sim.model.terrain import HeightMap, Material
from maarco_sim.simulator import Simulator

MARKER_PERIOD_NS = 100_000_000  # 10 Hz of sim time
THRUST_ARROW_SCALE = 0.05  # [m/N]: an arrow's length per newton of thrust
SURFACE_SHOWN_WITHIN = 1.0  # [m]: the surface is drawn while the vehicle is this close to it
SURFACE_SIZE = 4.0  # [m]
TERRAIN_SIZE = 12.0  # [m]: the ground is drawn as a square this wide under the vehicle ...
TERRAIN_GRID = 2.0  # [m]: ... its centre on this grid, so that it moves in steps, not every frame
HEIGHTMAP_VIEW = 6.0  # [m]: a height map's cells drawn within a square this wide under the vehicle
WORLD_REPEAT = 10  # the world's markers (terrain, ice, leads, regions) go in every 10th array (1 s), and when they move
REGION_LINE = 0.03  # [m]: a region's outline, this wide and this far above the ground
MATERIAL_COLOURS: dict[str, tuple[float, float, float, float]] = {  # RGBA of the built-in materials
    "dry_sand": (0.87, 0.77, 0.53, 1.0),
    "sandy_loam": (0.6, 0.46, 0.3, 1.0),
    "clay": (0.68, 0.38, 0.24, 1.0),
    "snow": (0.94, 0.95, 0.98, 1.0),
    "ice": (0.67, 0.84, 0.95, 0.9),
}
SOIL_COLOUR = (0.5, 0.45, 0.4, 1.0)  # a world file's own deformable material
LEAD_COLOUR = (0.1, 0.35, 0.6, 0.85)  # open water in an ice sheet
SHEET_ALPHA = 0.6  # an ice sheet's slab is see-through: the vehicle under it stays in view
LEAD_MARGIN = 0.002  # [m]: a lead's disc stands this far out of the slab's faces, so that it shows
RIGID_COLOUR = (0.75, 0.8, 0.85, 0.9)  # ... and its own rigid one
_ALONG_X = (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5))  # a marker's z axis turned onto x (x, y, z, w)


def _marker(stamp: Stamp, frame: str, namespace: str, marker_id: int, kind: int, rgba: tuple[float, ...]) -> Marker:
    marker = Marker()
    marker.header.stamp.sec, marker.header.stamp.nanosec = stamp
    marker.header.frame_id = frame
    marker.ns, marker.id, marker.type, marker.action = namespace, marker_id, kind, Marker.ADD
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = rgba
    marker.pose.orientation.w = 1.0
    marker.frame_locked = True
    return marker


class VehicleMarkers:
    """The vehicle's markers, built once: each step only what moves is set (the fills, the thrust
    arrows and their labels, the surface), then the array is encoded by the codec (wire), not
    through eight rclpy Marker objects."""

    def __init__(self, sim: Simulator, frames: FrameNames = DEFAULT_FRAMES) -> None:
        p = sim.model.params
        self.ballast_max = sim.model.coeff.ballast_max
        self.l_hd = p.l_hd
        body = frames.body
        console = MarkerFields(body, "maarco/console", 0, Marker.SPHERE, (0.9, 0.6, 0.1, 1.0))
        console.scale = [2 * p.a_cc, 2 * p.b_cc, 2 * p.b_cc]
        self.markers = [console]
        self.fills: list[MarkerFields] = []
        self.arrows: list[MarkerFields] = []
        for k, y in enumerate((p.d_hd, -p.d_hd)):
            drive = MarkerFields(body, "maarco/drives", k, Marker.CYLINDER, (0.3, 0.3, 0.35, 0.6))
            drive.position, drive.orientation_xyzw = [0.0, y, 0.0], _ALONG_X
            drive.scale = [2 * p.r_hd, 2 * p.r_hd, p.l_hd]
            water = MarkerFields(body, "maarco/fill", k, Marker.CYLINDER, (0.1, 0.4, 0.9, 0.8))
            water.position, water.orientation_xyzw = [0.0, y, 0.0], _ALONG_X
            water.scale = [1.6 * p.r_hd, 1.6 * p.r_hd, 0.0]
            arrow = MarkerFields(body, "maarco/thrust", k, Marker.ARROW, (0.9, 0.1, 0.1, 1.0))
            arrow.points = [[0.0, y, 0.0], [0.0, y, 0.0]]
            arrow.scale = [0.01, 0.02, 0.02]
            self.markers += [drive, water, arrow]
            self.fills.append(water)
            self.arrows.append(arrow)
        self.surface = MarkerFields(frames.world, "maarco/surface", 0, Marker.CUBE, (0.2, 0.6, 0.9, 0.25))
        self.markers.append(self.surface)
        ground = sim.realism.ground
        self.ground_plane = ground.seen_from_above if ground is not None else None
        self.terrain: MarkerFields | None = None
        self.sheet = ground.sheet if ground is not None else None
        self.leads: list[MarkerFields] = []
        self.regions: list[MarkerFields] = []
        if ground is not None:
            colour = _colour(ground.material)
            if self.sheet is None:
                self.terrain = MarkerFields(frames.world, "maarco/terrain", 0, Marker.TRIANGLE_LIST, colour)
                self.terrain.scale = [1.0, 1.0, 1.0]
            else:
                self.terrain = MarkerFields(frames.world, "maarco/ice", 0, Marker.CUBE, (*colour[:3], SHEET_ALPHA))
                self.leads = [
                    MarkerFields(frames.world, "maarco/leads", k, Marker.CYLINDER, LEAD_COLOUR, frame_locked=False)
                    for k in range(len(self.sheet.leads))
                ]
            self.terrain.frame_locked = False
            for k, region in enumerate(ground.regions):  # its outline on the ground, in its material's colour
                outline = MarkerFields(frames.world, "maarco/regions", k, Marker.LINE_STRIP, _colour(region.material))
                outline.scale, outline.frame_locked = [REGION_LINE, 0.0, 0.0], False
                shape = ground.seen_from_above
                outline.points = [[vx, vy, shape.height(vx, vy) + REGION_LINE] for vx, vy in region.polygon]
                outline.points.append(list(outline.points[0]))
                self.regions.append(outline)
        self.terrain_centre: tuple[float, float] | None = None
        self.world = [self.terrain, *self.leads, *self.regions] if self.terrain is not None else []
        self.sent = 0  # arrays serialized: the world's markers go in when they move, and every WORLD_REPEAT

    def serialized(self, stamp: Stamp, sim: Simulator, surface_z: float) -> bytes:
        """The MarkerArray at the current step, serialized (CDR)."""
        applied = sim.applied
        for k, (side, water, arrow) in enumerate(zip(("left", "right"), self.fills, self.arrows, strict=True)):
            fill = min(1.0, max(0.0, 0.5 - applied[2 + k] / (2 * self.ballast_max)))  # water: neutral half full
            water.scale[2] = max(1e-3, fill * self.l_hd)
            thrust = applied[k]
            arrow.points[1][0] = THRUST_ARROW_SCALE * thrust
            arrow.text = f"{side} {thrust:.2f} N"
        x, y, z = sim.state.position.tolist()
        surface = self.surface
        near = abs(z - surface_z) <= SURFACE_SHOWN_WITHIN  # else deleted, its pose and size zero
        surface.action = Marker.ADD if near else Marker.DELETE
        surface.position = [x, y, surface_z] if near else [0.0, 0.0, 0.0]
        surface.scale = [SURFACE_SIZE, SURFACE_SIZE, 0.002] if near else [0.0, 0.0, 0.0]
        moved = self.terrain is not None and self._place_terrain(x, y)
        world = moved or self.sent % WORLD_REPEAT == 0
        self.sent += 1
        return encode_marker_array(stamp, [*self.markers, *self.world] if world else self.markers)

    def _place_terrain(self, x: float, y: float) -> bool:
        """The ground's square (two triangles, exact on a plane; a height map's cells within it), or
        the ice sheet's slab and the leads within it, on the grid point nearest (x, y). False if
        that is where they were."""
        assert self.terrain is not None and self.ground_plane is not None
        centre = (TERRAIN_GRID * round(x / TERRAIN_GRID), TERRAIN_GRID * round(y / TERRAIN_GRID))
        if centre == self.terrain_centre:
            return False
        self.terrain_centre = centre
        half = 0.5 * TERRAIN_SIZE
        if self.sheet is not None:
            self._place_sheet(centre, half)
            return True
        shape = self.ground_plane
        if isinstance(shape, HeightMap):
            self.terrain.points = _heightmap_triangles(shape, centre, 0.5 * HEIGHTMAP_VIEW)
            return True
        corners = [(centre[0] + sx * half, centre[1] + sy * half) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        a, b, c, d = ([cx, cy, shape.height(cx, cy)] for cx, cy in corners)
        self.terrain.points = [a, b, c, a, c, d]  # counter-clockwise from above: the face up
        return True

    def _place_sheet(self, centre: tuple[float, float], half: float) -> None:
        """The slab, TERRAIN_SIZE square, underside to top; a lead whose open water (inside its
        edge, r - edge_width) reaches into the square is drawn through it as a cylinder, the
        others deleted."""
        assert self.terrain is not None and self.sheet is not None
        sheet = self.sheet
        thickness = sheet.top - sheet.underside
        self.terrain.position = [centre[0], centre[1], 0.5 * (sheet.top + sheet.underside)]
        self.terrain.scale = [TERRAIN_SIZE, TERRAIN_SIZE, thickness]
        for lead, drawn in zip(sheet.leads, self.leads, strict=True):
            dx = max(abs(lead.centre[0] - centre[0]) - half, 0.0)
            dy = max(abs(lead.centre[1] - centre[1]) - half, 0.0)
            radius = lead.radius - sheet.edge_width  # the open water through the sheet, inside its edge
            inside = math.hypot(dx, dy) < radius
            drawn.action = Marker.ADD if inside else Marker.DELETE
            drawn.position = [lead.centre[0], lead.centre[1], self.terrain.position[2]] if inside else [0.0] * 3
            drawn.scale = [2.0 * radius, 2.0 * radius, thickness + 2 * LEAD_MARGIN] if inside else [0.0] * 3


def _colour(material: Material) -> tuple[float, float, float, float]:
    """A material's RGBA: a built-in's own, else one for soil or for ice."""
    return MATERIAL_COLOURS.get(material.name, RIGID_COLOUR if material.rigid else SOIL_COLOUR)


def _heightmap_triangles(shape: HeightMap, centre: tuple[float, float], half: float) -> list[list[float]]:
    """The height map's cells within the square of half-width `half` [m] around `centre`, two
    triangles each through its four samples, counter-clockwise from above."""
    (nx, ny), (x0, y0), h = shape.shape, shape.origin, shape.spacing
    first_i, last_i = (
        max(0, math.floor((centre[0] - half - x0) / h)),
        min(nx - 1, math.ceil((centre[0] + half - x0) / h)),
    )
    first_j, last_j = (
        max(0, math.floor((centre[1] - half - y0) / h)),
        min(ny - 1, math.ceil((centre[1] + half - y0) / h)),
    )
    points: list[list[float]] = []
    for j in range(first_j, last_j):
        for i in range(first_i, last_i):
            a, b, c, d = (
                [x0 + ci * h, y0 + cj * h, shape.heights[cj][ci]]
                for ci, cj in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1))
            )
            points += [a, b, c, a, c, d]
    return points


def reference_marker(stamp: Stamp, frame: str, points: list[tuple[float, float, float]]) -> MarkerArray:
    """The reference path as a line strip in the world frame (the controller sends it on a change)."""
    line = _marker(stamp, frame, "maarco/reference", 0, Marker.LINE_STRIP, (0.1, 0.8, 0.2, 1.0))
    line.frame_locked = False
    line.scale.x = 0.01
    line.points = [Point(x=px, y=py, z=pz) for px, py, pz in points]
    array = MarkerArray()
    array.markers = [line]
    return array
