"""The real vehicle's equation of motion, compiled with Numba (ROS-free): the one implementation
that runs, for the simulator (one vehicle, `batch.CompiledVehicle`) and for the batch (a column
each, `batch.BatchModel`).

The equations are those of the slow reference `water_ballast.ReferenceVehicle` (the matrix form),
the sliced hydrostatics of `SlicedHull.immersion` (.hydrostatics), the screws of `ScrewDrives`
(.screw_drives), the contact of `SeaFloor` (.sea_floor) and the ground's of `GroundContact`
(.ground_contact), written out in scalars: M couples only
(u, r) and (w, p), two 2x2 systems and two scalars, since r_g lies along body y. At half fill, in
still water and deep, they are the paper's model. `batch` builds the tables these read and is the
interface; test_batch_model.py and test_batch_integration.py hold them to the reference to rounding.

A vehicle's figures are one row of `table` (N, len(Col)); its hull's discs are rows of the
(N, D) disc arrays (zero-length discs pad a vehicle with fewer). The state of column j is
x[:, j] = [p (3), q (4), nu (6), V_L, V_R, n_L, n_R, x_s, v_s, shear (18)]: position in odom [m],
the body-to-odom quaternion, body velocities [m/s, rad/s], the drums' water [m^3], the screws'
rates [rev/s], the sliding mass's position [m] and velocity [m/s] along body x, and the ground's
shear displacements [m] (ground_layout: across and along the blades per segment, the belly's).
"""

from __future__ import annotations

import enum
import math

import numba
import numpy as np
from numpy.typing import NDArray

from maarco_sim.model.compiled import Columns, compiled
from maarco_sim.model.ground_layout import (
    ALONG_ROW,
    ARC_POINTS,
    ARC_SINKAGE_MAX,
    BELLY_ROW,
    GROUND_ROWS,
    MAX_HEIGHTS,
    MAX_LEADS,
    MAX_REGION_VERTICES,
    MAX_REGIONS,
    SEGMENTS,
    SHEAR_ROW,
)
from maarco_sim.model.kinematics import Array

Flags = NDArray[np.bool_]
Immersion = tuple[float, float, float, float, float, float, float, bool, bool]  # see immersion
Rotation = tuple[float, float, float, float, float, float, float, float, float]  # r00, r01, ... r22
Wrench = tuple[float, float, float, float, float, float]
STATE_ROWS = SHEAR_ROW + GROUND_ROWS  # p, q, nu, V_L, V_R, n_L, n_R, x_s, v_s, the ground's shear (18)
DERIVATIVE_ROWS = STATE_ROWS  # the screws' rows are 0: they are stepped after RK4, exactly (ScrewDrives.next_rates)
SCRATCH_ROWS = 6  # rk4_column's working space, (SCRATCH_ROWS, STATE_ROWS): u, the hydrodynamics, k1 to k4
HYDRO = 18  # the hydrodynamics' scratch: added mass, quadratic and linear drag (6 each)
REPORT = HYDRO  # then the ground's report: per drive contact, load, sinkage, slip, torque; the belly's load
GROUND_REPORT = 11
MOTOR_LOADS = REPORT + GROUND_REPORT  # then each motor's load [N m] (screw_drives.motor_loads) [left, right]
HYDRO_ROWS = MOTOR_LOADS + 2  # the derivative's scratch space


_col = Columns()


class Col(enum.IntEnum):
    """The columns of a vehicle's row of the table."""

    M_T = _col()  # mass at half fill [kg]
    BUOYANCY = _col()  # B [N]
    WEIGHT = _col()  # the weight at half fill [N]: B in the paper's model, m_T g in the real vehicle's
    RHO = _col()  # [kg/m^3]
    G = _col()  # [m/s^2]
    D = _col()  # d_hd [m]
    Z_B = _col()  # [m]
    V_CYL = _col()  # a drum's volume [m^3]
    DRIVES_MASS = _col()  # both drives at half fill [kg]
    CONSOLE_IXX = _col()  # [kg m^2]
    CONSOLE_IYY = _col()
    CONSOLE_IZZ = _col()
    DRIVE_IX_PER_KG = _col()  # a drive's inertia about the origin per kg of it [m^2]
    DRIVE_IY_PER_KG = _col()
    DRIVE_IZ_PER_KG = _col()
    ADDED = _col(6)  # -X_udot ... -N_rdot [kg, kg m^2]
    QUADRATIC = _col(6)  # X_uu ... N_rr [kg/m, kg m^2]
    LINEAR = _col(6)  # the linear damping [N s/m, N m s/rad]
    CONSOLE_ADDED = _col(6)  # the console's share of the added mass (Fossen's signs)
    DRIVE_ADDED = _col(6)  # one drive's
    CONSOLE_QUADRATIC = _col(6)  # the console's share of the quadratic drag
    DRIVE_QUADRATIC = _col(6)  # one drive's
    GAINS = _col(4)  # force produced per newton commanded [T_L, T_R, b_L, b_R]
    WATER = _col()  # the ballast is water in the drums (1) or the ideal force (0)
    FILL_TIME_CONSTANT = _col()  # tau_fill [s]
    PUMP_FLOW_MAX = _col()  # Q_max [m^3/s]
    SURFACE = _col()  # (1) the sliced hydrostatics near the surface
    SURFACE_Z = _col()  # [m] in odom
    REACH = _col()  # no hull point is further from the origin [m]
    CONSOLE_VOLUME = _col()  # the sliced bodies' volumes [m^3]
    DRIVE_LEFT_VOLUME = _col()
    DRIVE_RIGHT_VOLUME = _col()
    HULL_VOLUME = _col()
    SCREWS = _col()  # (1) thrust from the screws' rotation
    K_T = _col()  # [N s^2]
    K_Q = _col()  # [N m s^2]
    LEAD = _col()  # [m/rev]
    N_MAX = _col()  # [rev/s]
    MOTOR_TIME_CONSTANT = _col()  # [s]
    TORQUE_MAX = _col()  # a motor's largest torque [N m] (inf: no limit)
    SPIN_INERTIA = _col()  # 2 pi J of a drum [N m s^2/rev] (screw_drives.drum_inertia)
    FLOOR = _col()  # (1) the sea floor holds the vehicle up
    FLOOR_Z = _col()  # the plane z = floor_z of odom [m]
    FLOOR_STIFFNESS = _col()  # k [N/m] per contact
    FLOOR_DAMPING = _col()  # c [N s/m] per contact
    FLOOR_REACH = _col()  # no hull point is further below the origin [m]
    A_CC = _col()  # the console's semi-axes along x and across [m]
    B_CC = _col()
    R_HD = _col()  # a drive's radius and length [m]
    L_HD = _col()
    STUCK = _col(2)  # faults: (1) a drum's water does not move [left, right]
    LEAK = _col(2)  # faults: water running into a drum [m^3/s]
    STOPPED = _col(2)  # faults: (1) a screw stands still
    SLIDING_MASS = _col()  # (1) the pitch actuator: a mass sliding along body x in the console
    M_S = _col()  # [kg]
    X_S_MAX = _col()  # its travel each way [m]
    SERVO_TIME_CONSTANT = _col()  # tau_s [s]
    SERVO_RATE_MAX = _col()  # v_max [m/s]
    SERVO_VELOCITY_TIME_CONSTANT = _col()  # tau_v [s]
    MASS_COMMAND = _col()  # the servo's set-point, held like the drives' commands [m]
    CONSOLE_Z = _col()  # the console's centre and the drive axes above the CM [m] (derivation.body_heights)
    DRIVE_Z = _col()
    RATE_MODE = _col(2)  # (1) a drive's motor follows RATE_COMMAND, not a thrust's set-point [left, right]
    RATE_COMMAND = _col(2)  # [rev/s], held like the drives' commands
    GROUND = _col()  # (1) the ground (ground_contact.py)
    GROUND_Z0 = _col()  # its plane through (0, 0, z0) of odom [m]
    GROUND_NORMAL = _col(3)  # its unit normal in odom, up
    SOIL_N = _col()  # the material (terrain.Material): Bekker's n [-]
    ARC_TABLE = _col(ARC_POINTS)  # ground_contact.arc_table: the sunk arc's integral over zeta^(n+1/2)
    SPRING_SCALE = _col()  # a segment's push per F(delta / R): dl k R^(n+1) [N]
    RUT_SCALE = _col()  # the rut's resistance per (delta / R)^(n+1): k R^(n+1) / (n + 1) [N/m]
    BELLY_MODULUS = _col()  # k = k_c / (2 b_cc) + k_phi [N/m^(n+2)]
    COHESION = _col()  # c [Pa]
    TAN_PHI = _col()  # tan(phi) [-]
    SHEAR_MODULUS = _col()  # K [m]
    SLIDING_FRICTION = _col()  # mu_t [-]
    RIGID = _col()  # (1) ice: a penalty contact, the blades biting with BLADE_BITE
    BLADE_BITE = _col()  # mu_b [-] (SOIL_N ... BLADE_BITE: a material's columns)
    NORMAL_DAMPING = _col()  # lambda [s/m]
    ICE_STIFFNESS = _col()  # a drive's [N/m]
    FRICTION_DISPLACEMENT = _col()  # Dahl's z_max [m]
    SHEAR_DAMPING = _col()  # 2 zeta sqrt(m_patch) [kg^0.5] (GroundContact.damping)
    SLIP_SPEED = _col()  # the compaction's regularising speed [m/s]
    LIFT_TIME_CONSTANT = _col()  # [s]
    TOW_FORCE = _col()  # a towed load's sliding friction F [N] (ground_contact.tow_pull)
    BLADE_RADIUS = _col()  # R = r_hd + h_b [m]
    BLADE_HEIGHT = _col()  # h_b [m]
    ICE = _col()  # (1) the ground is an ice sheet's two faces (terrain.IceSheet), not the plane
    ICE_TOP = _col()  # its top, z of odom [m]
    ICE_UNDERSIDE = _col()  # its underside [m]
    ICE_EDGE = _col()  # a lead's edge, the wedge from its top's rim to its underside's [m]
    UNDERSIDE_MATERIAL = _col(BLADE_BITE - SOIL_N + 1)  # its underside's material (SOIL_N ... BLADE_BITE: the top's)
    LEAD_COUNT = _col()  # its leads ...
    LEADS = _col(3 * MAX_LEADS)  # ... each (x, y) of its centre in odom and its radius [m]
    HEIGHTMAP = _col()  # (1) the ground's shape is a height map (terrain.HeightMap), not the plane
    HEIGHTMAP_ORIGIN = _col(2)  # (x0, y0) of odom of its first sample [m]
    HEIGHTMAP_SPACING = _col()  # [m]
    HEIGHTMAP_SHAPE = _col(2)  # its samples along x, along y
    HEIGHTS = _col(MAX_HEIGHTS)  # heights[j][i] at HEIGHTS + j * (samples along x) + i [m]
    REGION_COUNT = _col()  # the ground's regions of other materials (terrain.Region) ...
    REGION_SIZES = _col(MAX_REGIONS)  # ... each one's vertices ...
    REGION_POLYGONS = _col(2 * MAX_REGION_VERTICES * MAX_REGIONS)  # ... (x, y) of odom each [m] ...
    REGION_MATERIALS = _col((BLADE_BITE - SOIL_N + 1) * MAX_REGIONS)  # ... and its material (as SOIL_N ... BLADE_BITE)
    COUNT = _col.count


MATERIAL_WIDTH = Col.BLADE_BITE - Col.SOIL_N + 1  # a material's columns


@compiled()
def immersion(
    v: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    height: float,
    e1: float,
    e2: float,
    e3: float,
) -> Immersion:
    """SlicedHull.immersion: (console, left, right fractions, volume fraction, centre x, y, z of
    buoyancy in base_link [m], left and right drive centres wet)."""
    depth_of_origin = v[Col.SURFACE_Z] - height
    z_b = v[Col.Z_B]
    if depth_of_origin >= v[Col.REACH]:
        return 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, z_b, True, True
    if depth_of_origin <= -v[Col.REACH]:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, z_b, False, False
    s = math.hypot(e2, e3)
    console = left = right = 0.0  # the bodies' immersed volumes [m^3]
    immersed = cx = cy = cz = xi_volume = 0.0
    for k in range(len(radii)):
        c0, c1, c2 = centres[k, 0], centres[k, 1], centres[k, 2]
        depth = depth_of_origin - (c0 * e1 + c1 * e2 + c2 * e3)
        r = radii[k]
        if s < 1e-9:  # standing on end: each disc is wholly wet or dry
            area = math.pi * r * r if depth > 0.0 else 0.0
        else:
            delta = min(max(depth / s, -r), r)
            root = math.sqrt(max(r * r - delta * delta, 0.0))
            area = r * r * math.acos(-delta / r) + delta * root
            xi_volume += -2.0 / 3.0 * root**3 * lengths[k]
        volume = area * lengths[k]
        if bodies[k] == 0:
            console += volume
        elif bodies[k] == 1:
            left += volume
        else:
            right += volume
        immersed += volume
        cx += volume * c0
        cy += volume * c1
        cz += volume * c2
    if immersed <= 0.0:
        bx, by, bz = 0.0, 0.0, z_b
    else:
        lift = xi_volume / s if s >= 1e-9 else 0.0  # along the discs' in-plane up, (0, e2, e3) / s
        bx, by, bz = cx / immersed, (cy + lift * e2) / immersed, (cz + lift * e3) / immersed
    d, z_d = v[Col.D], v[Col.DRIVE_Z]
    wet_left = depth_of_origin - (d * e2 + z_d * e3) > 0.0
    wet_right = depth_of_origin - (-d * e2 + z_d * e3) > 0.0
    f_cc, f_l, f_r = console / v[Col.CONSOLE_VOLUME], left / v[Col.DRIVE_LEFT_VOLUME], right / v[Col.DRIVE_RIGHT_VOLUME]
    return f_cc, f_l, f_r, immersed / v[Col.HULL_VOLUME], bx, by, bz, wet_left, wet_right


@compiled(inline=True)
def screw_thrust(v: Array, n: float, axial_speed: float) -> float:
    """ScrewDrives.thrust: T [N] at rate n [rev/s] and axial speed through the water [m/s]."""
    thrust: float = v[Col.K_T] * abs(n) * (n - axial_speed / v[Col.LEAD])
    return thrust


@compiled()
def _screw_set_point(v: Array, thrust: float, axial_speed: float) -> float:
    """ScrewDrives.set_point: the rate [rev/s] giving `thrust` [N] at the axial speed, nearest slip-free."""
    slip_free = axial_speed / v[Col.LEAD]
    tau = thrust / v[Col.K_T]
    best, found = 0.0, False
    for sign in (1.0, -1.0):  # the branch n >= 0 (n^2 - s n = tau) or n < 0 (-n^2 + s n = tau)
        discriminant = slip_free * slip_free + sign * 4.0 * tau
        if discriminant >= 0.0:
            root = math.sqrt(discriminant)
            for n in (0.5 * (slip_free + root), 0.5 * (slip_free - root)):
                if (n >= 0.0) == (sign > 0.0) and (not found or abs(n - slip_free) < abs(best - slip_free)):
                    best, found = n, True
    n_max: float = v[Col.N_MAX]
    return min(max(best, -n_max), n_max)


@compiled(inline=True)
def _solve_symmetric3(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float, b0: float, b1: float, b2: float
) -> tuple[float, float, float]:
    """x of A x = b for the symmetric 3x3 A (its upper triangle), by Cramer's rule."""
    c00, c01, c02 = a11 * a22 - a12 * a12, a02 * a12 - a01 * a22, a01 * a12 - a02 * a11
    c11, c12, c22 = a00 * a22 - a02 * a02, a01 * a02 - a00 * a12, a00 * a11 - a01 * a01
    det = a00 * c00 + a01 * c01 + a02 * c02
    return (
        (c00 * b0 + c01 * b1 + c02 * b2) / det,
        (c01 * b0 + c11 * b1 + c12 * b2) / det,
        (c02 * b0 + c12 * b1 + c22 * b2) / det,
    )


@compiled(inline=True)
def _floor_wrench(
    v: Array,
    height: float,
    e1: float,
    e2: float,
    e3: float,
    uu: float,
    vv: float,
    ww: float,
    pp: float,
    qq: float,
    rr: float,
) -> tuple[float, float, float, float, float, float]:
    """SeaFloor.wrench: the floor's push [N, N m] in base_link at each body's lowest point below it
    (the console's spheroid, each drive's cylinder), a spring-damper along world up."""
    a, b, r, z_cc, z_d = v[Col.A_CC], v[Col.B_CC], v[Col.R_HD], v[Col.CONSOLE_Z], v[Col.DRIVE_Z]
    norm = math.sqrt((a * e1) ** 2 + (b * e2) ** 2 + (b * e3) ** 2)
    s = math.hypot(e2, e3)
    x_end = -math.copysign(0.5 * v[Col.L_HD], e1) if e1 != 0.0 else 0.0
    ry, rz = (-r * e2 / s, -r * e3 / s) if s > 1e-12 else (0.0, 0.0)
    k, c, d = v[Col.FLOOR_STIFFNESS], v[Col.FLOOR_DAMPING], v[Col.D]
    fx = fy = fz = mx = my = mz = 0.0
    for point in range(3):
        if point == 0:
            px, py, pz = -a * a * e1 / norm, -b * b * e2 / norm, z_cc - b * b * e3 / norm
        else:
            px, py, pz = x_end, (d if point == 1 else -d) + ry, z_d + rz
        depth = v[Col.FLOOR_Z] - (height + e1 * px + e2 * py + e3 * pz)
        if depth <= 0.0:
            continue
        vx, vy, vz = uu + qq * pz - rr * py, vv + rr * px - pp * pz, ww + pp * py - qq * px
        push = max(0.0, k * depth - c * (e1 * vx + e2 * vy + e3 * vz))
        gx, gy, gz = push * e1, push * e2, push * e3
        fx, fy, fz = fx + gx, fy + gy, fz + gz
        mx, my, mz = mx + py * gz - pz * gy, my + pz * gx - px * gz, mz + px * gy - py * gx
    return fx, fy, fz, mx, my, mz


@compiled(inline=True)
def _cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> tuple[float, float, float]:
    """a x b."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@compiled(inline=True)
def _shear_force(strength: float, j: float, j_rate: float, k: float, damping: float) -> float:
    """ground_contact.shear_force, with mobilised and mobilised_slope sharing one exponential."""
    chi = abs(j) / k
    if chi < 1e-4:
        phi, slope = chi / 2.0 - chi * chi / 6.0, 0.5 - chi / 3.0
    else:
        e = math.exp(-chi)
        phi, slope = 1.0 - (1.0 - e) / chi, (1.0 - e * (1.0 + chi)) / (chi * chi)
    force = math.copysign(strength * phi, j) + damping * math.sqrt(strength * slope / k) * j_rate
    return min(max(force, -strength), strength)


@compiled(inline=True)
def _friction_force(limit: float, z: float, z_rate: float, z_max: float, damping: float) -> float:
    """ground_contact.friction_force."""
    stiffness = limit / z_max * (1.0 - min(abs(z) / z_max, 1.0))
    force = limit * z / z_max + damping * math.sqrt(stiffness) * z_rate
    return min(max(force, -limit), limit)


@compiled(inline=True)
def _resisting(v: Array, speed: float) -> float:
    """GroundContact._resisting: -speed / sqrt(speed^2 + v_e^2)."""
    v_e = v[Col.SLIP_SPEED]
    return -speed / math.sqrt(speed * speed + v_e * v_e)


@compiled(inline=True)
def _sheet_plane(v: Array, up: bool, wx: float, wy: float) -> tuple[bool, float, float, float, float, float, float]:
    """IceSheet.contact_plane at (wx, wy) of odom [m]: (over open water, then the plane's unit
    normal g and a point p of it, odom)."""
    width, top, underside = v[Col.ICE_EDGE], v[Col.ICE_TOP], v[Col.ICE_UNDERSIDE]
    edge, ex, ey = -1, 0.0, 0.0
    for k in range(int(v[Col.LEAD_COUNT])):
        lead = Col.LEADS + 3 * k
        dx, dy = wx - v[lead], wy - v[lead + 1]
        rho = math.hypot(dx, dy)
        if rho < v[lead + 2] - width:
            return True, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if up and rho < v[lead + 2] and edge < 0:
            edge, ex, ey = k, dx / rho, dy / rho
    if not up:
        return False, 0.0, 0.0, -1.0, 0.0, 0.0, underside
    if edge < 0:
        return False, 0.0, 0.0, 1.0, 0.0, 0.0, top
    slope = (top - underside) / width
    norm = math.sqrt(1.0 + slope * slope)
    lead = Col.LEADS + 3 * edge
    inner = v[lead + 2] - width
    g0, g1, g2 = -slope * ex / norm, -slope * ey / norm, 1.0 / norm
    return False, g0, g1, g2, v[lead] + inner * ex, v[lead + 1] + inner * ey, underside


@compiled(inline=True)
def _heightmap_plane(v: Array, wx: float, wy: float) -> tuple[float, float, float, float, float, float]:
    """HeightMap.contact_plane at (wx, wy) of odom [m]: the tangent plane's unit normal g and its
    point p under (wx, wy), odom."""
    spacing, nx, ny = v[Col.HEIGHTMAP_SPACING], int(v[Col.HEIGHTMAP_SHAPE]), int(v[Col.HEIGHTMAP_SHAPE + 1])
    ux, uy = (wx - v[Col.HEIGHTMAP_ORIGIN]) / spacing, (wy - v[Col.HEIGHTMAP_ORIGIN + 1]) / spacing
    fx, fy = min(max(ux, 0.0), nx - 1.0), min(max(uy, 0.0), ny - 1.0)
    i, j = min(int(fx), nx - 2), min(int(fy), ny - 2)
    s, t = fx - i, fy - j
    k = Col.HEIGHTS + j * nx + i
    h00, h10, h01, h11 = v[k], v[k + 1], v[k + nx], v[k + nx + 1]
    h = h00 * (1.0 - s) * (1.0 - t) + h10 * s * (1.0 - t) + h01 * (1.0 - s) * t + h11 * s * t
    sx = ((h10 - h00) * (1.0 - t) + (h11 - h01) * t) / spacing if 0.0 < ux < nx - 1.0 else 0.0
    sy = ((h01 - h00) * (1.0 - s) + (h11 - h10) * s) / spacing if 0.0 < uy < ny - 1.0 else 0.0
    norm = math.sqrt(1.0 + sx * sx + sy * sy)
    return -sx / norm, -sy / norm, 1.0 / norm, wx, wy, h


@compiled(inline=True)
def _local_plane(v: Array, up: bool, wx: float, wy: float) -> tuple[bool, float, float, float, float, float, float]:
    """GroundSettings.contact_plane at (wx, wy) of odom [m] where it varies (a height map, an ice
    sheet with leads): (over open water, then the plane's unit normal g and a point p of it)."""
    if v[Col.HEIGHTMAP] != 0.0:
        g0, g1, g2, p0, p1, p2 = _heightmap_plane(v, wx, wy)
        return False, g0, g1, g2, p0, p1, p2
    return _sheet_plane(v, up, wx, wy)


@compiled(inline=True)
def _region_material(v: Array, wx: float, wy: float, base: int) -> int:
    """GroundSettings.material_at on the ground at (wx, wy) of odom [m]: the material columns'
    offset from SOIL_N of the first region whose polygon holds it (even-odd), else `base`."""
    for k in range(int(v[Col.REGION_COUNT])):
        count = int(v[Col.REGION_SIZES + k])
        first = Col.REGION_POLYGONS + 2 * MAX_REGION_VERTICES * k
        inside = False
        for e in range(count):
            a, b = first + 2 * e, first + 2 * ((e + 1) % count)
            x1, y1, x2, y2 = v[a], v[a + 1], v[b], v[b + 1]
            if (y1 > wy) != (y2 > wy) and wx < x1 + (wy - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        if inside:
            return Col.REGION_MATERIALS + MATERIAL_WIDTH * k - Col.SOIL_N
    return base


@compiled(inline=True)
def _in_body(r: Rotation, g0: float, g1: float, g2: float) -> tuple[float, float, float]:
    """R^T g: a direction of odom in base_link."""
    return r[0] * g0 + r[3] * g1 + r[6] * g2, r[1] * g0 + r[4] * g1 + r[7] * g2, r[2] * g0 + r[5] * g1 + r[8] * g2


@compiled(inline=True)
def _directions(
    n0: float, n1: float, n2: float, hand: float, lead: float, radius: float
) -> tuple[bool, float, float, float, float, float, float, float, float, float, float, float, float, float, float]:
    """A drive's directions where the plane of normal n (base_link) meets it, as GroundContact.evaluate
    takes them: (the drum's side faces the plane, then down's (d1, d2), e_c, the axis in the plane
    a, the blade's tangent t and its in-plane normal b)."""
    across = math.sqrt(n1 * n1 + n2 * n2)
    if across < 1e-9:
        return False, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    d1, d2 = -n1 / across, -n2 / across  # down, (0, d1, d2)
    c0, c1, c2 = 0.0, -d2, d1  # e_c = x x down
    a0, a1, a2 = _cross(c0, c1, c2, n0, n1, n2)
    bl0 = lead * a0 + hand * 2.0 * math.pi * radius * c0
    bl1 = lead * a1 + hand * 2.0 * math.pi * radius * c1
    bl2 = lead * a2 + hand * 2.0 * math.pi * radius * c2
    norm = math.sqrt(bl0 * bl0 + bl1 * bl1 + bl2 * bl2)
    t0, t1, t2 = bl0 / norm, bl1 / norm, bl2 / norm
    b0, b1, b2 = _cross(t0, t1, t2, n0, n1, n2)
    return True, d1, d2, c0, c1, c2, a0, a1, a2, t0, t1, t2, b0, b1, b2


@compiled(inline=True)
def _tow_pull(
    v: Array, r00: float, r01: float, r02: float, r10: float, r11: float, r12: float, uu: float, vv: float, ww: float
) -> tuple[float, float, float]:
    """ground_contact.tow_pull in base_link [N]: -F s h, h body x made level (odom), s = u_h /
    sqrt(u_h^2 + v_e^2) of the speed along it u_h [m/s], v_e the contact's slip_speed."""
    level = math.hypot(r00, r10)
    if level < 1e-9:  # standing on end: no heading to pull along
        return 0.0, 0.0, 0.0
    h0, h1 = r00 / level, r10 / level
    speed = (r00 * uu + r01 * vv + r02 * ww) * h0 + (r10 * uu + r11 * vv + r12 * ww) * h1
    pull = -v[Col.TOW_FORCE] * speed / math.sqrt(speed * speed + v[Col.SLIP_SPEED] * v[Col.SLIP_SPEED])
    f0, f1 = pull * h0, pull * h1
    return r00 * f0 + r10 * f1, r01 * f0 + r11 * f1, r02 * f0 + r12 * f1


@compiled()
def _ground_wrench(v: Array, x: Array, r: Rotation, out: Array, report: Array) -> Wrench:
    """GroundContact.evaluate: the ground's wrench [N, N m] in base_link at the state x, the
    rotation r (r00 ... r22); the shear states' rates into out[SHEAR_ROW:], the drives' contact,
    load [N], sinkage [m], slip and torque [N m] and the belly's load [N] into report (GROUND_REPORT).
    On an ice sheet the face on the vehicle's side of its mid-surface; each contact on the plane
    under its centre (GroundSettings.contact_plane: a height map's tangent plane; a face, a lead's
    edge or open water) and of the material there (material_at: a region's)."""
    r00, r01, r02, r10, r11, r12 = r[0], r[1], r[2], r[3], r[4], r[5]
    sheet = v[Col.ICE] != 0.0
    up = not sheet or x[2] >= 0.5 * (v[Col.ICE_TOP] + v[Col.ICE_UNDERSIDE])  # GroundSettings.contact_plane
    if not sheet:
        g0, g1, g2, z0 = v[Col.GROUND_NORMAL], v[Col.GROUND_NORMAL + 1], v[Col.GROUND_NORMAL + 2], v[Col.GROUND_Z0]
    elif up:
        g0, g1, g2, z0 = 0.0, 0.0, 1.0, v[Col.ICE_TOP]
    else:
        g0, g1, g2, z0 = 0.0, 0.0, -1.0, v[Col.ICE_UNDERSIDE]
    # each contact meets the plane under it (a height map's tangent plane; a sheet's face, edge or
    # none) and the material there (a region's)
    planes = v[Col.HEIGHTMAP] != 0.0 or (sheet and v[Col.LEAD_COUNT] != 0.0)
    regions = v[Col.REGION_COUNT] != 0.0
    per_point = planes or regions
    # the plane's normal in base_link and the origin's height along it (each contact's own with per_point)
    n0, n1, n2 = _in_body(r, g0, g1, g2)
    height0 = g0 * x[0] + g1 * x[1] + g2 * (x[2] - z0)
    uu, vv, ww, pp, qq, rr = x[7], x[8], x[9], x[10], x[11], x[12]
    face_mat = (
        0 if up else Col.UNDERSIDE_MATERIAL - Col.SOIL_N
    )  # the face's material columns: the top's, or the underside's
    mat = face_mat
    rigid = v[Col.RIGID + mat] != 0.0
    soil_n, radius = v[Col.SOIL_N + mat], v[Col.BLADE_RADIUS]
    l_hd, d, lead = v[Col.L_HD], v[Col.D], v[Col.LEAD]
    segment = l_hd / SEGMENTS
    z_max, lift, damping = v[Col.FRICTION_DISPLACEMENT], v[Col.LIFT_TIME_CONSTANT], v[Col.NORMAL_DAMPING]
    shear_damping = v[Col.SHEAR_DAMPING]
    mu_t = v[Col.SLIDING_FRICTION + mat]
    fx = fy = fz = mx = my = mz = 0.0
    for i in range(GROUND_REPORT):
        report[i] = 0.0
    step = ARC_SINKAGE_MAX / (ARC_POINTS - 1)
    drive_z = v[Col.DRIVE_Z]
    for i in range(2):
        hand = -1.0 if i == 0 else 1.0
        y = d if i == 0 else -d
        spin = hand * 2.0 * math.pi * x[15 + i]
        weighted_slip = weighted_spin = 0.0
        for k in range(SEGMENTS):
            row_j, row_z = SHEAR_ROW + i * SEGMENTS + k, ALONG_ROW + i * SEGMENTS + k
            j, z = x[row_j], x[row_z]
            px = -0.5 * l_hd + (k + 0.5) * segment
            if per_point:  # the plane and the material under the segment's centre
                wx = x[0] + r00 * px + r01 * y + r02 * drive_z
                wy = x[1] + r10 * px + r11 * y + r12 * drive_z
                if planes:
                    opened, g0, g1, g2, q0, q1, q2 = _local_plane(v, up, wx, wy)
                    if opened:
                        out[row_j], out[row_z] = -j / lift, -z / lift
                        continue
                    n0, n1, n2 = _in_body(r, g0, g1, g2)
                    height0 = g0 * (x[0] - q0) + g1 * (x[1] - q1) + g2 * (x[2] - q2)
                if regions:
                    mat = _region_material(v, wx, wy, face_mat)
                    rigid, soil_n, mu_t = v[Col.RIGID + mat] != 0.0, v[Col.SOIL_N + mat], v[Col.SLIDING_FRICTION + mat]
            if planes or k == 0:  # the drive's directions at its lowest line (once a drive on one plane)
                facing, d1, d2, c0, c1, c2, a0, a1, a2, t0, t1, t2, b0, b1, b2 = _directions(
                    n0, n1, n2, hand, lead, radius
                )
            if not facing:  # standing on end: the drum's side does not face the ground
                out[row_j], out[row_z] = -j / lift, -z / lift
                continue
            py, pz = y + radius * d1, drive_z + radius * d2
            depth = -(height0 + (n0 * px + n1 * py + n2 * pz))
            if depth <= 0.0:
                out[row_j], out[row_z] = -j / lift, -z / lift
                continue
            wx, wy, wz = _cross(pp, qq, rr, px, py, pz)
            vx, vy, vz = uu + wx, vv + wy, ww + wz
            depth_rate = -(n0 * vx + n1 * vy + n2 * vz)
            sinkage = depth / radius
            cos0 = max(1.0 - sinkage, 0.0)
            rut = 0.0
            if rigid:
                spring = v[Col.ICE_STIFFNESS] * segment / l_hd * depth
            else:  # the arc's integral from its table (ground_contact.arc_integral)
                position = sinkage / step
                m = min(int(position), ARC_POINTS - 2)
                table = Col.ARC_TABLE + mat + m
                g = v[table] + (position - m) * (v[table + 1] - v[table])
                power = sinkage ** (soil_n + 0.5)
                spring = v[Col.SPRING_SCALE + mat] * power * g
                rut = v[Col.RUT_SCALE + mat] * power * math.sqrt(sinkage)
            normal = max(0.0, spring * (1.0 + damping * depth_rate))
            chord = 2.0 * radius * math.sqrt(1.0 - cos0 * cos0)
            sx, sy, sz = spin * radius * c0, spin * radius * c1, spin * radius * c2
            ex, ey, ez = vx + sx, vy + sy, vz + sz  # v_rel, then in the plane
            off = n0 * ex + n1 * ey + n2 * ez
            ex, ey, ez = ex - off * n0, ey - off * n1, ez - off * n2
            v_axial, v_side = vx * a0 + vy * a1 + vz * a2, vx * c0 + vy * c1 + vz * c2
            relax = max(abs(v_axial) / l_hd, abs(v_side) / max(chord, v[Col.BLADE_HEIGHT]))
            if rigid:
                strength = v[Col.BLADE_BITE + mat] * normal
            else:
                strength = v[Col.COHESION + mat] * chord * segment + normal * v[Col.TAN_PHI + mat]
            v_b, v_t = ex * b0 + ey * b1 + ez * b2, ex * t0 + ey * t1 + ez * t2
            out[row_j] = v_b - relax * j
            out[row_z] = v_t - abs(v_t) * z / z_max
            f_b = -_shear_force(strength, j, out[row_j], v[Col.SHEAR_MODULUS + mat], shear_damping)
            f_t = -_friction_force(mu_t * normal, z, out[row_z], z_max, shear_damping)
            f_axial = segment / l_hd * chord * rut * _resisting(v, v_axial)
            f_side = segment * rut * _resisting(v, v_side)
            gx = normal * n0 + f_b * b0 + f_t * t0 + f_axial * a0 + f_side * c0
            gy = normal * n1 + f_b * b1 + f_t * t1 + f_axial * a1 + f_side * c1
            gz = normal * n2 + f_b * b2 + f_t * t2 + f_axial * a2 + f_side * c2
            fx, fy, fz = fx + gx, fy + gy, fz + gz
            hx, hy, hz = _cross(px, py, pz, gx, gy, gz)
            mx, my, mz = mx + hx, my + hy, mz + hz
            report[5 * i] = 1.0
            report[5 * i + 1] += normal
            report[5 * i + 2] = max(report[5 * i + 2], depth)
            report[5 * i + 4] += radius * (d1 * gz - d2 * gy)  # (R down x g) . x
            weighted_slip += normal * v_b
            weighted_spin += normal * (sx * b0 + sy * b1 + sz * b2)
        report[5 * i + 3] = weighted_slip / weighted_spin if abs(weighted_spin) > 1e-12 else 0.0
    # the belly: the console's lowest point, on the plane under the console's centre
    a, b = v[Col.A_CC], v[Col.B_CC]
    z1, z2 = x[BELLY_ROW], x[BELLY_ROW + 1]
    console_z = v[Col.CONSOLE_Z]
    if per_point:
        wx, wy = x[0] + r02 * console_z, x[1] + r12 * console_z
        if planes:
            opened, g0, g1, g2, q0, q1, q2 = _local_plane(v, up, wx, wy)
            if opened:
                out[BELLY_ROW], out[BELLY_ROW + 1] = -z1 / lift, -z2 / lift
                return fx, fy, fz, mx, my, mz
            n0, n1, n2 = _in_body(r, g0, g1, g2)
            height0 = g0 * (x[0] - q0) + g1 * (x[1] - q1) + g2 * (x[2] - q2)
        if regions:
            mat = _region_material(v, wx, wy, face_mat)
            rigid, soil_n, mu_t = v[Col.RIGID + mat] != 0.0, v[Col.SOIL_N + mat], v[Col.SLIDING_FRICTION + mat]
    across = math.hypot(n1, n2)
    norm = math.sqrt((a * n0) ** 2 + (b * n1) ** 2 + (b * n2) ** 2)
    px, py, pz = -a * a * n0 / norm, -b * b * n1 / norm, console_z - b * b * n2 / norm
    depth = -(height0 + (n0 * px + n1 * py + n2 * pz))
    if depth <= 0.0 or across < 1e-9:
        out[BELLY_ROW], out[BELLY_ROW + 1] = -z1 / lift, -z2 / lift
        return fx, fy, fz, mx, my, mz
    wx, wy, wz = _cross(pp, qq, rr, px, py, pz)
    vx, vy, vz = uu + wx, vv + wy, ww + wz
    depth_rate = -(n0 * vx + n1 * vy + n2 * vz)
    rut = 0.0 if rigid else v[Col.BELLY_MODULUS + mat] * depth ** (soil_n + 1.0) / (soil_n + 1.0)
    spring = v[Col.ICE_STIFFNESS] * depth if rigid else 2.0 * math.pi * a * rut
    normal = max(0.0, spring * (1.0 + damping * depth_rate))
    d1, d2 = -n1 / across, -n2 / across
    p0, p1, p2 = _cross(0.0, -d2, d1, n0, n1, n2)  # body x in the plane
    q0, q1, q2 = _cross(n0, n1, n2, p0, p1, p2)
    gx, gy, gz = normal * n0, normal * n1, normal * n2
    for offset in range(2):
        e0, e1, e2 = (p0, p1, p2) if offset == 0 else (q0, q1, q2)
        state = z1 if offset == 0 else z2
        radius_of_curvature = b if offset == 0 else a * a / b  # across the motion: the width of the rut
        width = 2.0 * math.sqrt(min(2.0 * radius_of_curvature * depth, radius_of_curvature * radius_of_curvature))
        speed = vx * e0 + vy * e1 + vz * e2
        out[BELLY_ROW + offset] = speed - abs(speed) * state / z_max
        friction = _friction_force(mu_t * normal, state, out[BELLY_ROW + offset], z_max, shear_damping)
        tangential = width * rut * _resisting(v, speed) - friction
        gx, gy, gz = gx + tangential * e0, gy + tangential * e1, gz + tangential * e2
    fx, fy, fz = fx + gx, fy + gy, fz + gz
    hx, hy, hz = _cross(px, py, pz, gx, gy, gz)
    report[10] = normal
    return fx, fy, fz, mx + hx, my + hy, mz + hz


@compiled(inline=True)
def column_derivative(
    v: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    x: Array,
    u: Array,
    c0: float,
    c1: float,
    c2: float,
    out: Array,
    hydro: Array,
) -> None:
    """ReferenceVehicle.derivative of one vehicle: d/dt of x into out (STATE_ROWS), for the inputs u (4)
    [N] as produced (gains applied) and the world current (c0, c1, c2) [m/s] in odom; a vehicle's
    row of each table; `hydro` (HYDRO_ROWS) is scratch space, the ground's report (GROUND_REPORT)
    and the motors' loads (MOTOR_LOADS) left in its tail."""
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    uu, vv, ww, pp, qq, rr = x[7], x[8], x[9], x[10], x[11], x[12]
    fill_l, fill_r = x[13], x[14]
    r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
    r01 = 2.0 * (qx * qy - qw * qz)
    r02 = 2.0 * (qx * qz + qw * qy)
    r10 = 2.0 * (qx * qy + qw * qz)
    r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    r12 = 2.0 * (qy * qz - qw * qx)
    r20 = 2.0 * (qx * qz - qw * qy)
    r21 = 2.0 * (qy * qz + qw * qx)
    r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    e1, e2, e3 = r20, r21, r22  # world up in body axes
    surface = v[Col.SURFACE] != 0.0
    submerged = True
    f_cc = f_l = f_r = volume_fraction = 1.0
    bx, by, bz = 0.0, 0.0, v[Col.Z_B]
    wet_l = wet_r = True
    if surface:
        f_cc, f_l, f_r, volume_fraction, bx, by, bz, wet_l, wet_r = immersion(
            v, centres, radii, lengths, bodies, x[2], e1, e2, e3
        )
        submerged = f_cc == 1.0 and f_l == 1.0 and f_r == 1.0
    # the pumps: first order toward the fill of the commanded net buoyancy, within the drum
    rho, g, d, v_cyl = v[Col.RHO], v[Col.G], v[Col.D], v[Col.V_CYL]
    water = v[Col.WATER] != 0.0
    rate_l = rate_r = 0.0
    if water:
        q_max = v[Col.PUMP_FLOW_MAX]
        for i in range(2):
            fill = fill_l if i == 0 else fill_r
            target = min(max(0.5 * v_cyl - u[2 + i] / (rho * g), 0.0), v_cyl)
            rate = (
                0.0 if v[Col.STUCK + i] != 0.0 else min(max((target - fill) / v[Col.FILL_TIME_CONSTANT], -q_max), q_max)
            )
            rate += v[Col.LEAK + i]
            if surface and not (wet_l if i == 0 else wet_r):
                rate = min(rate, 0.0)  # a drive floods only while under water; it can always pump out
            if (fill <= 0.0 and rate < 0.0) or (fill >= v_cyl and rate > 0.0):
                rate = 0.0
            if i == 0:
                rate_l = rate
            else:
                rate_r = rate
    cu = r00 * c0 + r10 * c1 + r20 * c2  # the current in body axes
    cv = r01 * c0 + r11 * c1 + r21 * c2
    cw = r02 * c0 + r12 * c1 + r22 * c2
    ur, vr, wr = uu - cu, vv - cv, ww - cw  # relative to the water
    dm_l, dm_r = rho * (fill_l - 0.5 * v_cyl), rho * (fill_r - 0.5 * v_cyl)
    m = v[Col.M_T] + dm_l + dm_r
    my = d * (dm_l - dm_r)  # m y_g
    drives_mass = v[Col.DRIVES_MASS] + dm_l + dm_r
    i_x = v[Col.CONSOLE_IXX] + drives_mass * v[Col.DRIVE_IX_PER_KG]
    i_y = v[Col.CONSOLE_IYY] + drives_mass * v[Col.DRIVE_IY_PER_KG]
    i_z = v[Col.CONSOLE_IZZ] + drives_mass * v[Col.DRIVE_IZ_PER_KG]
    sliding = v[Col.SLIDING_MASS] != 0.0
    x_s = v_s = a_s = mxg = 0.0
    if sliding:  # the mass at x_s: the CG moves along x, I_yy and I_zz grow (sliding_mass.py)
        x_s, v_s = x[17], x[18]
        mxg = v[Col.M_S] * x_s  # m x_g
        i_y += v[Col.M_S] * x_s * x_s
        i_z += v[Col.M_S] * x_s * x_s
        x_max, target = v[Col.X_S_MAX], v[Col.MASS_COMMAND]
        target = min(max(target, -x_max), x_max)
        rate_max = v[Col.SERVO_RATE_MAX]
        wanted = min(max((target - x_s) / v[Col.SERVO_TIME_CONSTANT], -rate_max), rate_max)
        a_s = (wanted - v_s) / v[Col.SERVO_VELOCITY_TIME_CONSTANT]
    buoyancy = v[Col.BUOYANCY]
    t_l, t_r, b_l, b_r = u[0], u[1], u[2], u[3]
    # hydro: the added mass [0:6], the quadratic [6:12] and the linear drag [12:18]
    if submerged:
        for i in range(6):
            hydro[i], hydro[6 + i], hydro[12 + i] = (
                v[Col.ADDED + i],
                v[Col.QUADRATIC + i],
                v[Col.LINEAR + i],
            )
    else:  # each body's share scales with its immersion
        f_hd = f_l + f_r
        for i in range(6):
            hydro[i] = -(f_cc * v[Col.CONSOLE_ADDED + i] + f_hd * v[Col.DRIVE_ADDED + i])
            hydro[6 + i] = f_cc * v[Col.CONSOLE_QUADRATIC + i] + f_hd * v[Col.DRIVE_QUADRATIC + i]
            hydro[12 + i] = volume_fraction * v[Col.LINEAR + i]
        buoyancy *= volume_fraction
        if v[Col.SCREWS] == 0.0:
            t_l, t_r = t_l * f_l, t_r * f_r  # a screw in air gives no thrust
    xa, ya, za, ka, ma, na = hydro[0], hydro[1], hydro[2], hydro[3], hydro[4], hydro[5]
    screw_torque = q_l = q_r = 0.0
    if v[Col.SCREWS] != 0.0:  # thrust and reaction torque from the screws' rotation and slip
        n_l, n_r = x[15], x[16]
        axial_l, axial_r = ur - rr * d, ur + rr * d
        t_l, t_r = screw_thrust(v, n_l, axial_l), screw_thrust(v, n_r, axial_r)
        q_l = v[Col.K_Q] * abs(n_l) * (n_l - axial_l / v[Col.LEAD])  # + for the left drum, - for the right
        q_r = -v[Col.K_Q] * abs(n_r) * (n_r - axial_r / v[Col.LEAD])
        if not submerged:
            t_l, t_r, q_l, q_r = t_l * f_l, t_r * f_r, q_l * f_l, q_r * f_r
        screw_torque = q_l + q_r
    # tau: thrusts along x at (0, +-d, 0), the ideal ballast along world up
    fx, fy, fz = t_l + t_r, 0.0, 0.0
    mx, m_y, mz = screw_torque, 0.0, d * (t_r - t_l)
    if not water:
        b_sum = b_l + b_r
        fx, fy, fz = fx + e1 * b_sum, e2 * b_sum, e3 * b_sum
        mx, mz = mx + d * e3 * (b_l - b_r), mz + d * e1 * (b_r - b_l)
    for side, rate in ((1.0, rate_l), (-1.0, rate_r)):
        if rate > 0.0:  # intake: F = -rho Vdot (v_r + w x r_i) at r_i = (0, side d, 0)
            k = -rho * rate
            gx, gy, gz = k * (ur - rr * side * d), k * vr, k * (wr + pp * side * d)
            fx, fy, fz = fx + gx, fy + gy, fz + gz
            mx, mz = mx + side * d * gz, mz - side * d * gx
    # - C_RB(nu) nu
    wxv0, wxv1, wxv2 = qq * ww - rr * vv, rr * uu - pp * ww, pp * vv - qq * uu
    rgxw0, rgxw2 = my * rr / m, -my * pp / m
    fx += -m * wxv0 + m * (qq * rgxw2)  # r_g x w = (rgxw0, 0, rgxw2)
    fy += -m * wxv1 + m * (rr * rgxw0 - pp * rgxw2)
    fz += -m * wxv2 + m * (-qq * rgxw0)
    mx += -my * wxv2 - (qq * i_z * rr - rr * i_y * qq)
    m_y += -(rr * i_x * pp - pp * i_z * rr)
    mz += my * wxv0 - (pp * i_y * qq - qq * i_x * pp)
    # - C_A(nu_r) nu_r
    a10, a11, a12 = xa * ur, ya * vr, za * wr
    a20, a21, a22 = ka * pp, ma * qq, na * rr
    fx -= qq * a12 - rr * a11
    fy -= rr * a10 - pp * a12
    fz -= pp * a11 - qq * a10
    mx -= (vr * a12 - wr * a11) + (qq * a22 - rr * a21)
    m_y -= (wr * a10 - ur * a12) + (rr * a20 - pp * a22)
    mz -= (ur * a11 - vr * a10) + (pp * a21 - qq * a20)
    # - D(nu_r) nu_r
    fx += (hydro[6] * abs(ur) + hydro[12]) * ur
    fy += (hydro[7] * abs(vr) + hydro[13]) * vr
    fz += (hydro[8] * abs(wr) + hydro[14]) * wr
    mx += (hydro[9] * abs(pp) + hydro[15]) * pp
    m_y += (hydro[10] * abs(qq) + hydro[16]) * qq
    mz += (hydro[11] * abs(rr) + hydro[17]) * rr
    # - g(eta): (B - W) e; -W r_g x e + B r_b x e
    weight = v[Col.WEIGHT] + g * (dm_l + dm_r)
    fx += (buoyancy - weight) * e1
    fy += (buoyancy - weight) * e2
    fz += (buoyancy - weight) * e3
    mx += -g * my * e3 + buoyancy * (by * e3 - bz * e2)
    m_y += buoyancy * (bz * e1 - bx * e3)
    mz += g * my * e1 + buoyancy * (bx * e2 - by * e1)
    if v[Col.FLOOR] != 0.0 and x[2] - v[Col.FLOOR_REACH] <= v[Col.FLOOR_Z]:  # the sea floor's push
        gx, gy, gz, hx, hy, hz = _floor_wrench(v, x[2], e1, e2, e3, uu, vv, ww, pp, qq, rr)
        fx, fy, fz, mx, m_y, mz = fx + gx, fy + gy, fz + gz, mx + hx, m_y + hy, mz + hz
    if v[Col.GROUND] != 0.0:  # the ground's push and traction; the shear states' rates
        rotation = (r00, r01, r02, r10, r11, r12, r20, r21, r22)
        gx, gy, gz, hx, hy, hz = _ground_wrench(v, x, rotation, out, hydro[REPORT : REPORT + GROUND_REPORT])
        fx, fy, fz, mx, m_y, mz = fx + gx, fy + gy, fz + gz, mx + hx, m_y + hy, mz + hz
        q_l, q_r = q_l + hydro[REPORT + 4], q_r + hydro[REPORT + 9]  # the ground's torques on the drums
        if v[Col.TOW_FORCE] != 0.0:  # a towed load's pull, at the origin
            tx, ty, tz = _tow_pull(v, r00, r01, r02, r10, r11, r12, uu, vv, ww)
            fx, fy, fz = fx + tx, fy + ty, fz + tz
    else:
        for i in range(SHEAR_ROW, STATE_ROWS):
            out[i] = 0.0
    # screw_drives.motor_loads: what each motor must give to hold its rate, in the rate's sense
    # (the drum spins h 2 pi n about body x, h = -1 left, +1 right)
    hydro[MOTOR_LOADS], hydro[MOTOR_LOADS + 1] = q_l, -q_r
    # + M_A nu_c_dot, nu_c_dot = v_c x w
    fx += xa * (cv * rr - cw * qq)
    fy += ya * (cw * pp - cu * rr)
    fz += za * (cu * qq - cv * pp)
    m00, m55, m22, m33 = m + xa, i_z + na, m + za, i_x + ka
    if sliding:
        # C_RB and g(eta) of the CG's x (m x_g): m w x (r_g x w), -m r_g x (w x v), -W r_g x e
        fx += mxg * (qq * qq + rr * rr)
        fy -= mxg * pp * qq
        fz -= mxg * pp * rr
        m_y += mxg * wxv2 + g * mxg * e3
        mz -= mxg * wxv1 + g * mxg * e2
        # the moving mass: the servo's reaction and the Coriolis of its motion (sliding_mass.reaction)
        k = 2.0 * v[Col.M_S] * v_s
        fx -= v[Col.M_S] * a_s
        fy -= k * rr
        fz += k * qq
        m_y -= k * x_s * qq
        mz -= k * x_s * rr
        # M nu_dot = f: (u, v, r) and (w, p, q) coupled by m y_g and m x_g
        out[7], out[8], out[12] = _solve_symmetric3(m00, 0.0, -my, m + ya, mxg, m55, fx, fy, mz)
        out[9], out[10], out[11] = _solve_symmetric3(m22, my, -mxg, m33, 0.0, i_y + ma, fz, mx, m_y)
    else:  # M nu_dot = f: (u, r) and (w, p) coupled by m y_g, v and q alone
        det_ur = m00 * m55 - my * my
        det_wp = m22 * m33 - my * my
        out[7] = (m55 * fx + my * mz) / det_ur
        out[8] = fy / (m + ya)
        out[9] = (m33 * fz - my * mx) / det_wp
        out[10] = (m22 * mx - my * fz) / det_wp
        out[11] = m_y / (i_y + ma)
        out[12] = (m00 * mz + my * fx) / det_ur
    out[0] = r00 * uu + r01 * vv + r02 * ww
    out[1] = r10 * uu + r11 * vv + r12 * ww
    out[2] = r20 * uu + r21 * vv + r22 * ww
    out[3] = 0.5 * (-qx * pp - qy * qq - qz * rr)
    out[4] = 0.5 * (qw * pp + qy * rr - qz * qq)
    out[5] = 0.5 * (qw * qq - qx * rr + qz * pp)
    out[6] = 0.5 * (qw * rr + qx * qq - qy * pp)
    out[13] = rate_l
    out[14] = rate_r
    out[15] = out[16] = 0.0  # the screws: stepped exactly after RK4
    out[17] = v_s
    out[18] = a_s


@compiled()
def derivatives(
    table: Array, centres: Array, radii: Array, lengths: Array, bodies: Array, x: Array, u: Array, current: Array
) -> Array:
    """(STATE_ROWS, N) d/dt of the states x (STATE_ROWS, N) under the commands u (4, N) [N] (the gains applied
    here) and the world current (3, N) [m/s]."""
    n = x.shape[1]
    out = np.empty((DERIVATIVE_ROWS, n))
    xj, uj, dx, hydro = np.empty(STATE_ROWS), np.empty(4), np.empty(DERIVATIVE_ROWS), np.empty(HYDRO_ROWS)
    for j in range(n):
        for i in range(STATE_ROWS):
            xj[i] = x[i, j]
        for i in range(4):
            uj[i] = u[i, j] * table[j, Col.GAINS + i]
        column_derivative(
            table[j],
            centres[j],
            radii[j],
            lengths[j],
            bodies[j],
            xj,
            uj,
            current[0, j],
            current[1, j],
            current[2, j],
            dx,
            hydro,
        )
        for i in range(DERIVATIVE_ROWS):
            out[i, j] = dx[i]
    return out


@compiled(parallel=True)
def rk4_steps(
    table: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    x: Array,
    u: Array,
    h: Array,
    current: Array,
    threads: int,
) -> tuple[Array, Flags]:
    """One RK4 step of h[j] [s] of every column of x (STATE_ROWS, N) under u (4, N) [N] and the world
    current (3, N) [m/s] held: the quaternion normalised, the fills kept within the drums, then
    the screws' motors stepped toward their set-points exactly (as ReferenceVehicle.step).
    Returns (the new states, which vehicles' steps were not finite; their states are left as
    they were). The columns are shared out over `threads` of Numba's threads."""
    n = x.shape[1]
    y = np.empty_like(x)
    bad = np.zeros(n, dtype=np.bool_)
    threads = max(1, min(threads, n))
    for t in numba.prange(threads):
        _rk4_columns(
            table, centres, radii, lengths, bodies, x, u, h, current, t * n // threads, (t + 1) * n // threads, y, bad
        )
    return y, bad


@compiled()
def _rk4_columns(
    table: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    x: Array,
    u: Array,
    h: Array,
    current: Array,
    first: int,
    end: int,
    y: Array,
    bad: Flags,
) -> None:
    """rk4_steps of the columns first to end - 1, into y and bad."""
    x0, xs, scratch = np.empty(STATE_ROWS), np.empty(STATE_ROWS), np.empty((SCRATCH_ROWS, STATE_ROWS))
    for j in range(first, end):
        for i in range(STATE_ROWS):
            x0[i] = x[i, j]
        finite = rk4_column(
            table[j],
            centres[j],
            radii[j],
            lengths[j],
            bodies[j],
            x0,
            u[:, j],
            h[j],
            current[0, j],
            current[1, j],
            current[2, j],
            xs,
            scratch,
        )
        bad[j] = not finite
        for i in range(STATE_ROWS):
            y[i, j] = xs[i] if finite else x0[i]


@compiled(inline=True)
def rk4_column(
    v: Array,
    c: Array,
    r: Array,
    ln: Array,
    b: Array,
    x0: Array,
    u: Array,
    h: float,
    c0: float,
    c1: float,
    c2: float,
    xs: Array,
    scratch: Array,
) -> bool:
    """One RK4 step of h [s] of one vehicle (its rows of the tables): the state x0 (STATE_ROWS) under
    the commands u (4) [N] and the world current (c0, c1, c2) [m/s] held, into xs: the quaternion
    normalised, the fills kept within the drums, then the screws' motors stepped toward their
    set-points exactly (as ReferenceVehicle.step). False if the step is not finite (xs is
    then not a state). `scratch` (SCRATCH_ROWS, STATE_ROWS) is working space."""
    uj, hydro = scratch[0], scratch[1]
    k1, k2, k3, k4 = scratch[2], scratch[3], scratch[4], scratch[5]
    for i in range(STATE_ROWS):
        xs[i] = x0[i]
    for i in range(4):
        uj[i] = u[i] * v[Col.GAINS + i]
    column_derivative(v, c, r, ln, b, xs, uj, c0, c1, c2, k1, hydro)
    loads = (hydro[MOTOR_LOADS], hydro[MOTOR_LOADS + 1])  # at x0
    for i in range(DERIVATIVE_ROWS):
        xs[i] = x0[i] + 0.5 * h * k1[i]
    column_derivative(v, c, r, ln, b, xs, uj, c0, c1, c2, k2, hydro)
    for i in range(DERIVATIVE_ROWS):
        xs[i] = x0[i] + 0.5 * h * k2[i]
    column_derivative(v, c, r, ln, b, xs, uj, c0, c1, c2, k3, hydro)
    for i in range(DERIVATIVE_ROWS):
        xs[i] = x0[i] + h * k3[i]
    column_derivative(v, c, r, ln, b, xs, uj, c0, c1, c2, k4, hydro)
    h6 = h / 6.0
    total = 0.0
    for i in range(DERIVATIVE_ROWS):
        xs[i] = x0[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        total += xs[i]
    norm = math.sqrt(xs[3] * xs[3] + xs[4] * xs[4] + xs[5] * xs[5] + xs[6] * xs[6])
    if not math.isfinite(norm + total) or norm == 0.0:
        return False
    for i in range(3, 7):
        xs[i] /= norm
    v_cyl = v[Col.V_CYL]
    xs[13], xs[14] = min(max(xs[13], 0.0), v_cyl), min(max(xs[14], 0.0), v_cyl)
    if v[Col.SCREWS] != 0.0:  # the motors toward the set-points of the (unscaled) thrusts
        axial_l, axial_r = axial_speeds(v, x0, c0, c1, c2)
        decay = math.exp(-h / v[Col.MOTOR_TIME_CONSTANT])
        n_max = v[Col.N_MAX]
        for i in range(2):
            if v[Col.RATE_MODE + i] != 0.0:  # a rate command: the motor's set-point itself
                target = min(max(v[Col.RATE_COMMAND + i], -n_max), n_max)
            else:
                target = _screw_set_point(v, u[i], axial_l if i == 0 else axial_r)
            if v[Col.STOPPED + i] != 0.0:
                xs[15 + i] = 0.0
            else:
                lagged = target + (x0[15 + i] - target) * decay
                xs[15 + i] = _torque_limited(v, x0[15 + i], lagged, loads[i], h)
    return True


@compiled(inline=True)
def _torque_limited(v: Array, n0: float, n1: float, load: float, h: float) -> float:
    """ScrewDrives.torque_limited: the rate n1 [rev/s] the lag reaches h [s] on from n0, or, where
    that asks more of the motor than TORQUE_MAX against the load [N m], the rate its largest torque
    reaches."""
    torque = load + v[Col.SPIN_INERTIA] * (n1 - n0) / h
    if abs(torque) <= v[Col.TORQUE_MAX]:
        return n1
    limit, inertia = float(v[Col.TORQUE_MAX]), float(v[Col.SPIN_INERTIA])
    return n0 + h * (math.copysign(limit, torque) - load) / inertia


@compiled(inline=True)
def axial_speeds(v: Array, x: Array, c0: float, c1: float, c2: float) -> tuple[float, float]:
    """ReferenceVehicle.axial_speeds: each drive centre's surge through the water [m/s]."""
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    current_x = (1.0 - 2.0 * (qy * qy + qz * qz)) * c0 + 2.0 * (qx * qy + qw * qz) * c1 + 2.0 * (qx * qz - qw * qy) * c2
    surge, yaw_rate, d = x[7] - current_x, x[12], v[Col.D]
    return surge - yaw_rate * d, surge + yaw_rate * d


@compiled(inline=True)
def drive_applied(v: Array, x: Array, current: Array, u: Array, out: Array) -> None:
    """Simulator.applied of one vehicle into out (4) [N]: the actuators' output u (4) but for the
    screws' thrusts at their rates (in the current (3) [m/s]) and the drums' static net buoyancy
    -rho g (V_i - V_cyl / 2), where those are on."""
    for i in range(4):
        out[i] = u[i]
    if v[Col.SCREWS] != 0.0:
        axial_l, axial_r = axial_speeds(v, x, current[0], current[1], current[2])
        out[0] = screw_thrust(v, x[15], axial_l)
        out[1] = screw_thrust(v, x[16], axial_r)
    if v[Col.WATER] != 0.0:
        for i in range(2):
            out[2 + i] = -v[Col.G] * (v[Col.RHO] * (x[13 + i] - 0.5 * v[Col.V_CYL]))
