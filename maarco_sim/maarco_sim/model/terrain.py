"""The ground under MAARCO (docs/terrain.md), ROS-free: its shape and what it is made of.

A material is Bekker and Wong's: the pressure-sinkage law p = (k_c / b + k_phi) z^n, the soil's
shear strength s = c + p tan(phi) mobilised over the shear displacement j as Janosi and Hanamoto's
tau = s (1 - exp(-j / K)), and the friction mu_t of the drum and blade sliding along the blade. Ice
is rigid: a stiff penalty contact whose blades bite with mu_b across and slide with mu_t along.
Every figure is in SI units here; the world file (maarco_sim.world_file) takes Wong's kN, kPa and
degrees. The ground is a plane z = z0 + s_x x + s_y y of odom (a slope; level when s = 0).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Sequence
from types import MappingProxyType
from typing import Protocol

from maarco_sim.model.ground_layout import MAX_HEIGHTS, MAX_LEADS, MAX_REGION_VERTICES, MAX_REGIONS


@dataclasses.dataclass(frozen=True)
class Material:
    """A ground's terramechanics (docs/terrain.md, Materials). `rigid`: ice-like, a penalty contact
    (the Bekker and Mohr-Coulomb figures unused), its blades' bite `blade_bite`."""

    name: str
    n: float = 1.0  # Bekker's sinkage exponent [-]
    k_c: float = 0.0  # cohesive modulus [N/m^(n+1)]
    k_phi: float = 0.0  # frictional modulus [N/m^(n+2)]
    cohesion: float = 0.0  # c [Pa]
    friction_angle: float = 0.0  # phi [rad]
    shear_modulus: float = 0.01  # Janosi-Hanamoto's K [m]
    sliding_friction: float = 0.0  # mu_t, drum and blade sliding along the blade [-]
    rigid: bool = False  # ice: a penalty contact, no sinkage law, no rut
    blade_bite: float = 0.0  # mu_b, the blades' resistance across themselves on a rigid ground [-]

    def __post_init__(self) -> None:
        checks = {
            "n": self.n > 0.0,
            "k_c": self.k_c >= 0.0,
            "k_phi": self.k_phi >= 0.0,
            "cohesion": self.cohesion >= 0.0,
            "friction_angle": 0.0 <= self.friction_angle < 0.5 * math.pi,
            "shear_modulus": self.shear_modulus > 0.0,
            "sliding_friction": self.sliding_friction >= 0.0,
            "blade_bite": self.blade_bite >= 0.0,
        }
        for key, ok in checks.items():
            if not (ok and math.isfinite(float(getattr(self, key)))):
                raise ValueError(f"material {self.name!r}: {key} = {getattr(self, key)!r} is out of range")
        if not self.rigid and self.k_c + self.k_phi <= 0.0:
            raise ValueError(f"material {self.name!r}: a deformable ground needs k_c or k_phi above 0")

    def modulus(self, width: float) -> float:
        """Bekker's k = k_c / b + k_phi [N/m^(n+2)] for a contact of width b [m]."""
        return self.k_c / width + self.k_phi


def _wong(name: str, n: float, k_c: float, k_phi: float, c: float, phi: float, k: float, mu_t: float) -> Material:
    """A soil from Wong's units: k_c [kN/m^(n+1)], k_phi [kN/m^(n+2)], c [kPa], phi [deg], K [m]."""
    return Material(name, n, k_c * 1e3, k_phi * 1e3, c * 1e3, math.radians(phi), k, mu_t)


# Bekker-Wong figures of Wong, Theory of Ground Vehicles, 4th ed. (2008), Table 2.3; K and mu_t
# are assumed (docs/terrain.md says where each comes from and how a rig's measurements replace it).
MATERIALS: MappingProxyType[str, Material] = MappingProxyType(
    {
        "dry_sand": _wong("dry_sand", 1.1, 0.99, 1528.43, 1.04, 28.0, 0.025, 0.35),
        "sandy_loam": _wong("sandy_loam", 0.7, 5.27, 1515.04, 1.72, 29.0, 0.025, 0.35),
        "clay": _wong("clay", 0.5, 13.19, 692.15, 4.14, 13.0, 0.01, 0.25),
        "snow": _wong("snow", 1.6, 4.37, 196.72, 1.03, 19.7, 0.04, 0.1),
        "ice": Material("ice", shear_modulus=0.001, sliding_friction=0.05, rigid=True, blade_bite=0.15),
    }
)


@dataclasses.dataclass(frozen=True)
class GroundPlane:
    """The ground z = z0 + s_x x + s_y y of odom [m] (x, y in odom)."""

    z0: float = 0.0  # [m]
    slope: tuple[float, float] = (0.0, 0.0)  # (s_x, s_y) = dz/dx, dz/dy [-]

    def height(self, x: float, y: float) -> float:
        """h(x, y) [m]."""
        return self.z0 + self.slope[0] * x + self.slope[1] * y

    def normal(self) -> tuple[float, float, float]:
        """The unit normal, pointing out of the ground (up), in odom."""
        s_x, s_y = self.slope
        norm = math.sqrt(1.0 + s_x * s_x + s_y * s_y)
        return (-s_x / norm, -s_y / norm, 1.0 / norm)

    def distance(self, point: Sequence[float]) -> float:
        """How far the point (x, y, z of odom) [m] is above the plane, along its normal (negative: under it)."""
        return (point[2] - self.height(point[0], point[1])) * self.normal()[2]

    def open_at(self, x: float, y: float) -> bool:
        """Nowhere open: a ground has no leads."""
        return False

    def local(self, x: float, y: float) -> GroundPlane:
        """The plane itself, wherever it is looked at."""
        return self


@dataclasses.dataclass(frozen=True)
class HeightMap:
    """The ground z = h(x, y) of odom [m] from a grid of heights, bilinear between its samples:
    heights[j][i] at (x0 + i spacing, y0 + j spacing). Beyond the grid its edge is held level."""

    origin: tuple[float, float]  # (x0, y0) of odom [m]: where heights[0][0] is
    spacing: float  # between neighbouring samples [m]
    heights: tuple[tuple[float, ...], ...]  # rows along y, each along x [m]

    def __post_init__(self) -> None:
        rows, columns = len(self.heights), len(self.heights[0]) if self.heights else 0
        if rows < 2 or columns < 2 or any(len(row) != columns for row in self.heights):
            raise ValueError(f"a height map needs rows of one length, at least 2 x 2 samples, got {rows} rows")
        if rows * columns > MAX_HEIGHTS:
            raise ValueError(f"a height map has at most {MAX_HEIGHTS} samples, got {rows} x {columns}")
        if not (math.isfinite(self.spacing) and self.spacing > 0.0):
            raise ValueError(f"a height map's spacing must be above 0 m, got {self.spacing!r}")
        if not all(math.isfinite(h) for row in self.heights for h in row) or not all(map(math.isfinite, self.origin)):
            raise ValueError("a height map's origin and heights must be finite")

    @property
    def shape(self) -> tuple[int, int]:
        """(samples along x, along y)."""
        return len(self.heights[0]), len(self.heights)

    def sample(self, x: float, y: float) -> tuple[float, float, float]:
        """(h, dh/dx, dh/dy) at (x, y) of odom [m, -, -]: the cell's bilinear surface (level across
        the grid's edge, beyond it)."""
        nx, ny = self.shape
        fx = min(max((x - self.origin[0]) / self.spacing, 0.0), nx - 1.0)
        fy = min(max((y - self.origin[1]) / self.spacing, 0.0), ny - 1.0)
        i, j = min(int(fx), nx - 2), min(int(fy), ny - 2)
        s, t = fx - i, fy - j
        h00, h10 = self.heights[j][i], self.heights[j][i + 1]
        h01, h11 = self.heights[j + 1][i], self.heights[j + 1][i + 1]
        h = h00 * (1.0 - s) * (1.0 - t) + h10 * s * (1.0 - t) + h01 * (1.0 - s) * t + h11 * s * t
        inside_x = 0.0 < (x - self.origin[0]) / self.spacing < nx - 1.0
        inside_y = 0.0 < (y - self.origin[1]) / self.spacing < ny - 1.0
        sx = ((h10 - h00) * (1.0 - t) + (h11 - h01) * t) / self.spacing if inside_x else 0.0
        sy = ((h01 - h00) * (1.0 - s) + (h11 - h10) * s) / self.spacing if inside_y else 0.0
        return h, sx, sy

    def height(self, x: float, y: float) -> float:
        """h(x, y) [m]."""
        return self.sample(x, y)[0]

    def local(self, x: float, y: float) -> GroundPlane:
        """The tangent plane of the ground at (x, y) of odom [m] (what a sensor there sees)."""
        h, sx, sy = self.sample(x, y)
        return GroundPlane(h - sx * x - sy * y, (sx, sy))

    def contact_plane(self, x: float, y: float) -> ContactPlane:
        """The tangent plane at (x, y), through the ground's point there."""
        h, sx, sy = self.sample(x, y)
        norm = math.sqrt(1.0 + sx * sx + sy * sy)
        return ContactPlane((-sx / norm, -sy / norm, 1.0 / norm), (x, y, h))


class Surface(Protocol):
    """What a sensor's beam meets (a Face, a HeightMap): the plane to take for it near (x, y) of odom [m]."""

    def local(self, x: float, y: float) -> Face: ...


class Face(Surface, Protocol):
    """A plane a sensor's beam meets (GroundPlane, SheetFace; a height map's tangent plane): its
    unit normal out of the solid, a point's distance on that side [m], and where it is open (an
    ice sheet's leads)."""

    def normal(self) -> tuple[float, float, float]: ...

    def distance(self, point: Sequence[float]) -> float: ...

    def open_at(self, x: float, y: float) -> bool: ...


@dataclasses.dataclass(frozen=True)
class Region:
    """A patch of the ground of another material: a polygon of odom's (x, y) [m], its vertices in
    order (either way round), closed from the last back to the first."""

    polygon: tuple[tuple[float, float], ...]
    material: Material

    def __post_init__(self) -> None:
        if not 3 <= len(self.polygon) <= MAX_REGION_VERTICES:
            raise ValueError(f"a region's polygon has 3 to {MAX_REGION_VERTICES} vertices, got {len(self.polygon)}")
        if not all(math.isfinite(c) for vertex in self.polygon for c in vertex):
            raise ValueError(f"a region's vertices must be finite, got {self.polygon}")

    def contains(self, x: float, y: float) -> bool:
        """(x, y) of odom [m] is inside the polygon (even-odd: a ray along +x crosses it an odd number of times)."""
        inside = False
        count = len(self.polygon)
        for k in range(count):
            (x1, y1), (x2, y2) = self.polygon[k], self.polygon[(k + 1) % count]
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        return inside


@dataclasses.dataclass(frozen=True)
class Lead:
    """A lead: a circle of open water in an ice sheet."""

    centre: tuple[float, float]  # (x, y) of odom [m]
    radius: float  # [m]

    def __post_init__(self) -> None:
        if not (all(math.isfinite(c) for c in self.centre) and math.isfinite(self.radius) and self.radius > 0.0):
            raise ValueError(f"a lead needs a finite centre and a radius above 0 m, got {self!r}")


@dataclasses.dataclass(frozen=True)
class ContactPlane:
    """The plane a contact point meets: g . (w - p) = 0 for w in odom, g its unit normal out of the
    solid, p a point of it [m]."""

    g: tuple[float, float, float]
    p: tuple[float, float, float]

    def height(self, point: Sequence[float]) -> float:
        """How far the point (odom [m]) is out of the solid, along g (negative: in it)."""
        g, p = self.g, self.p
        return g[0] * (point[0] - p[0]) + g[1] * (point[1] - p[1]) + g[2] * (point[2] - p[2])


@dataclasses.dataclass(frozen=True)
class IceSheet:
    """A level sheet of ice floating on the water at rest (it does not move), over the whole world
    but for its leads. Its draft is t rho_ice / rho, the rest above the surface; its top and its
    underside are the contact's two faces, and a vehicle meets the one on its side of the sheet's
    mid-surface (docs/terrain.md, Ice sheets). A lead's edge is a wedge `edge_width` wide: the top
    ends at the lead's radius r and falls, as a cone, to the underside at r - edge_width, where the
    open water through the sheet begins (0: a vertical edge)."""

    thickness: float  # t [m]
    surface_z: float  # the water's surface, z of odom [m] (sim_node's surface_z)
    water_density: float  # rho [kg/m^3] (the vehicle's)
    leads: tuple[Lead, ...] = ()
    density: float = 917.0  # rho_ice [kg/m^3]
    edge_width: float = 0.0  # w [m]: a lead's edge, from its top's rim in to its underside's

    def __post_init__(self) -> None:
        if not (math.isfinite(self.thickness) and self.thickness > 0.0):
            raise ValueError(f"an ice sheet's thickness must be above 0 m, got {self.thickness!r}")
        if not (math.isfinite(self.density) and 0.0 < self.density < self.water_density):
            raise ValueError(f"ice of density {self.density!r} kg/m^3 does not float on {self.water_density} kg/m^3")
        if len(self.leads) > MAX_LEADS:
            raise ValueError(f"an ice sheet has at most {MAX_LEADS} leads, got {len(self.leads)}")
        if not (math.isfinite(self.edge_width) and self.edge_width >= 0.0):
            raise ValueError(f"an ice sheet's edge_width must be 0 m or more, got {self.edge_width!r}")
        for lead in self.leads:
            if self.edge_width >= lead.radius:
                raise ValueError(f"the edge_width {self.edge_width} m must be less than every lead's radius: {lead}")

    def contact_plane(self, up: bool, x: float, y: float) -> ContactPlane | None:
        """The plane that a contact at (x, y) of odom [m] meets on the top (`up`) or the underside:
        the face itself, a lead's edge (the cone's tangent plane there, on the top), or None over
        open water (within r - edge_width of a lead's centre; on the top, within r without an edge)."""
        if not up:
            for lead in self.leads:
                if math.hypot(x - lead.centre[0], y - lead.centre[1]) < lead.radius - self.edge_width:
                    return None
            return ContactPlane((0.0, 0.0, -1.0), (0.0, 0.0, self.underside))
        edge: ContactPlane | None = None
        for lead in self.leads:
            dx, dy = x - lead.centre[0], y - lead.centre[1]
            rho = math.hypot(dx, dy)
            inner = lead.radius - self.edge_width
            if rho < inner:
                return None
            if rho < lead.radius and edge is None:  # on its edge: the cone rising from the tip at r - w
                edge = self._edge_plane(lead, dx / rho, dy / rho)
        return edge if edge is not None else ContactPlane((0.0, 0.0, 1.0), (0.0, 0.0, self.top))

    def _edge_plane(self, lead: Lead, ex: float, ey: float) -> ContactPlane:
        """The tangent plane of a lead's edge along the radial direction (ex, ey): through the
        wedge's tip (r - w, the underside) and its rim (r, the top)."""
        slope = (self.top - self.underside) / self.edge_width
        norm = math.sqrt(1.0 + slope * slope)
        inner = lead.radius - self.edge_width
        tip = (lead.centre[0] + inner * ex, lead.centre[1] + inner * ey, self.underside)
        return ContactPlane((-slope * ex / norm, -slope * ey / norm, 1.0 / norm), tip)

    @property
    def top(self) -> float:
        """Its top face, z of odom [m]: the surface plus the freeboard t (1 - rho_ice / rho)."""
        return self.surface_z + self.thickness * (1.0 - self.density / self.water_density)

    @property
    def underside(self) -> float:
        """Its underside, z of odom [m]: the surface less the draft t rho_ice / rho."""
        return self.surface_z - self.thickness * self.density / self.water_density

    def below(self, z: float) -> bool:
        """A vehicle whose origin is at height z [m] meets the underside (below the mid-surface), else the top."""
        return z < 0.5 * (self.top + self.underside)

    def in_lead(self, x: float, y: float) -> bool:
        """(x, y) of odom [m] is within a lead's rim: no top there (seen from above)."""
        return any(math.hypot(x - lead.centre[0], y - lead.centre[1]) < lead.radius for lead in self.leads)

    def open_below(self, x: float, y: float) -> bool:
        """(x, y) of odom [m] is open water through the sheet: no underside there (seen from below)."""
        return any(
            math.hypot(x - lead.centre[0], y - lead.centre[1]) < lead.radius - self.edge_width for lead in self.leads
        )


@dataclasses.dataclass(frozen=True)
class SheetFace:
    """An ice sheet's top (`up`) or underside as a sensor's beam meets it: open over its leads."""

    sheet: IceSheet
    up: bool

    def normal(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 1.0) if self.up else (0.0, 0.0, -1.0)

    def distance(self, point: Sequence[float]) -> float:
        return point[2] - self.sheet.top if self.up else self.sheet.underside - point[2]

    def open_at(self, x: float, y: float) -> bool:
        return self.sheet.in_lead(x, y) if self.up else self.sheet.open_below(x, y)

    def local(self, x: float, y: float) -> SheetFace:
        return self


@dataclasses.dataclass(frozen=True)
class ContactSettings:
    """How the screws and the belly meet the ground (sim_node's ground_* parameters; all assumed,
    docs/terrain.md says why each)."""

    normal_damping: float = 10.0  # lambda of the Hunt-Crossley damping, N = N_s (1 + lambda dz/dt) [s/m]
    ice_stiffness: float = 2.0e4  # a drive's penalty stiffness on a rigid ground [N/m], per metre of drum pro rata
    friction_displacement: float = 0.005  # Dahl's z_max: the creep before friction slides [m]
    shear_damping_ratio: float = 0.5  # zeta of the shear states: sigma_1 = 2 zeta sqrt(k m), m the mass per patch [-]
    slip_speed: float = 0.01  # the compaction's resistance reaches its full value above this speed [m/s]
    lift_time_constant: float = 0.05  # a lifted patch forgets its shear displacement in this [s]

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"ground contact: {field.name} = {value!r} must be a positive number")


@dataclasses.dataclass(frozen=True)
class GroundSettings:
    """The ground the vehicle drives on: a plane (or a height map) of one material, or (`sheet`) an
    ice sheet's two faces (the plane then unused; its top of `material`, its underside of
    `underside`), and how the contact behaves."""

    plane: GroundPlane = dataclasses.field(default_factory=GroundPlane)
    material: Material = MATERIALS["sandy_loam"]  # the ground's; an ice sheet's top's (snow on it, or its ice)
    contact: ContactSettings = dataclasses.field(default_factory=ContactSettings)
    sheet: IceSheet | None = None
    underside_material: Material | None = None  # an ice sheet's underside's, if not the top's
    heightmap: HeightMap | None = None  # the ground's shape, in place of `plane`
    regions: tuple[Region, ...] = ()  # patches of other materials on the ground (the first that holds a point)
    tow_force: float = 0.0  # F [N]: a load towed behind on the ground, its sliding friction (ground_contact.tow_pull)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tow_force) and self.tow_force >= 0.0):
            raise ValueError(f"a towed load's pull is a force of 0 N or more, got {self.tow_force!r}")
        if len(self.regions) > MAX_REGIONS:
            raise ValueError(f"a ground has at most {MAX_REGIONS} regions, got {len(self.regions)}")
        if self.regions and self.sheet is not None:
            raise ValueError("an ice sheet has no regions (its top's material is `material`, snow or its ice)")

    def material_at(self, z: float, x: float, y: float) -> Material:
        """The material a contact at (x, y) of odom [m] meets, for a vehicle whose origin is at
        height z [m]: the first region that holds (x, y), else the ground's; on an ice sheet its
        top's or its underside's by the side of its mid-surface."""
        if self.underneath(z):
            return self.underside
        for region in self.regions:
            if region.contains(x, y):
                return region.material
        return self.material

    @property
    def underside(self) -> Material:
        """The material of an ice sheet's underside: its ice (the top's material unless set apart)."""
        return self.material if self.underside_material is None else self.underside_material

    def underneath(self, z: float) -> bool:
        """A vehicle whose origin is at height z [m] is under an ice sheet (meets its underside)."""
        return self.sheet is not None and self.sheet.below(z)

    @property
    def seen_from_above(self) -> GroundPlane | HeightMap:
        """What a viewer sees of it from above (its `height(x, y)`): the ground's plane or height
        map, or the sheet's top."""
        if self.sheet is not None:
            return GroundPlane(self.sheet.top)
        return self.plane if self.heightmap is None else self.heightmap

    def faces(self) -> list[Surface]:
        """What the sensors' beams meet: the ground (its plane or its height map), or the sheet's top
        and underside."""
        if self.sheet is None:
            return [self.plane if self.heightmap is None else self.heightmap]
        return [SheetFace(self.sheet, True), SheetFace(self.sheet, False)]

    def contact_plane(self, z: float, x: float, y: float) -> ContactPlane | None:
        """The plane a contact at (x, y) of odom [m] meets, for a vehicle whose origin is at height
        z [m]: the ground's plane; on an ice sheet its face on that side, a lead's edge, or None
        over open water (IceSheet.contact_plane)."""
        if self.heightmap is not None:
            return self.heightmap.contact_plane(x, y)
        if self.sheet is None:
            return ContactPlane(self.plane.normal(), (0.0, 0.0, self.plane.z0))
        return self.sheet.contact_plane(not self.sheet.below(z), x, y)


class Medium(enum.IntEnum):
    """Where the vehicle is (maarco_msgs/DriveState's MEDIUM_* constants)."""

    WATER = 0  # wholly under water, off the ground
    SURFACE = 1  # floating, partly out of the water
    GROUND = 2  # its screws bear on the ground
    ICE = 3  # on a rigid ground
    UNDER_ICE = 4  # against an ice sheet's underside
    AIR = 5  # out of the water and off the ground
