"""The tracker's PATH mode for one column of a batch, compiled with Numba (ROS-free): the body-form
law (maarco_control.law) and the allocation (maarco_control.allocation) in the same order as the
scalar forms, on the paper's model of each vehicle's controller; on a world, the switch to the land
law by the medium (maarco_control.tracker) and the land law itself (maarco_control.land_law), its
rates held by the plant as a DriveRateCommand is. `batch.run_batch` builds the tables and is the
interface; test_batch_loop.py and test_batch_short.py hold the batch to single runs.

Column j of the states x (19, N) is maarco_sim.model.batch's [p, q, nu, ...]; the controller's
figures for vehicle j are row j of `table` (N, len(Col)).
"""

from __future__ import annotations

import enum
import math

import numba
import numpy as np

from maarco_control.allocation import SINGULAR_E3, damped_allocation
from maarco_control.land_law import LandMode
from maarco_sim.model.batch_kernel import (
    DERIVATIVE_ROWS,
    GROUND_REPORT,
    REPORT,
    SCRATCH_ROWS,
    STATE_ROWS,
    Flags,
    _region_material,
    column_derivative,
    drive_applied,
    immersion,
    rk4_column,
)
from maarco_sim.model.batch_kernel import Col as PlantCol
from maarco_sim.model.compiled import Columns, compiled
from maarco_sim.model.kinematics import Array
from maarco_sim.model.terrain import Medium

_col = Columns()


class Col(enum.IntEnum):
    """The columns of a vehicle's row of the controller's table."""

    M = _col()  # m_T [kg]
    ADDED = _col(6)  # X_udot ... N_rdot (Fossen's signs) [kg, kg m^2]
    INERTIA = _col(3)  # I_xx, I_yy, I_zz [kg m^2]
    MASS_DIAG = _col(6)  # the diagonal of M [kg, kg m^2]
    QUADRATIC = _col(6)  # X_uu ... N_rr
    LINEAR = _col(6)  # the linear damping
    BZ = _col()  # W z_b [N m]
    D = _col()  # d_hd [m]
    GAINS = _col(4)  # the drives' force per newton commanded
    LIMITS = _col(4)  # T_max, T_max, b_max, b_max [N]
    LAMBDA = _col(6)  # lambda [1/s]
    K = _col(6)  # K [N s/m, N m s/rad]
    SLIDING_MASS = _col()  # (1) the pitch channel: the law's pitch moment by the sliding mass
    M_S = _col()  # the controller's m_s [kg]
    X_S_MAX = _col()  # and its travel [m]
    G = _col()  # [m/s^2]
    LAND = _col()  # (1) the land law drives on the ground (controller_node's land)
    LAND_MODE = _col()  # its mode: 0 auto (by the reference), LandMode.STEER or LandMode.CRAB
    LAND_HOLD_TIME = _col()  # [s] off the ground before the water law takes back over
    LAND_LEAVE_DISTANCE = _col()  # [m] a reference this far off the face, away from it, leaves it
    LAND_K_ALONG = _col()  # [1/s] (land_law.LandGains, in its order)
    LAND_K_LATERAL = _col()  # [1/m^2]
    LAND_K_HEADING = _col()  # [1/s]
    LAND_K_CRAB = _col()  # [1/s]
    LAND_RATE_MAX = _col()  # [rev/s]
    LAND_RATE_SLEW = _col()  # [rev/s^2]
    LAND_ESTIMATE_TIME = _col()  # [s]
    LAND_PRIOR_WEIGHT = _col()  # [rev^2/s]
    LAND_TURN_MIN = _col()  # [-]
    LAND_LEAD = _col()  # the screws' lead p [m/rev]
    LAND_BLADE_RADIUS = _col()  # R = r_hd + h_b [m]
    LAND_HALF_TRACK = _col()  # d_hd [m]
    COUNT = _col.count


STEER, CRAB = float(LandMode.STEER), float(LandMode.CRAB)  # the land law's modes, as its state holds them
WATER, SURFACE, GROUND = int(Medium.WATER), int(Medium.SURFACE), int(Medium.GROUND)  # terrain.Medium
ICE, UNDER_ICE, AIR = int(Medium.ICE), int(Medium.UNDER_ICE), int(Medium.AIR)

_land = Columns()


class Land(enum.IntEnum):
    """The columns of a vehicle's row of the land law's state (tracker.Tracker's and land_law.LandLaw's)."""

    ON_LAND = _land()  # (1) the land law drove the last cycle
    OFF_SINCE = _land()  # [s] on land, when the medium left the ground (nan: it has not)
    MODE = _land()  # LandMode.STEER or CRAB
    UNDER_ICE = _land()  # (1) upside down, the prior mirrored
    RATES = _land(2)  # the last commanded rates [rev/s]
    TIME = _land()  # of its last update [s] (nan: none since it started)
    SUMS = _land(5)  # GroundResponse's weighted sums: m u, m^2, d v, d r, d^2
    PRIOR = _land(3)  # GroundPrior: a [m/rev], g_v [m/rev], g_r [rad/rev]
    CANNOT_TURN = _land()  # (1) steering measured a turn below turn_min: auto crabs
    COUNT = _land.count


def land_state(count: int) -> Array:
    """The land law's state of `count` vehicles before their first cycle (LandLaw's initial state)."""
    state = np.zeros((count, Land.COUNT))
    state[:, Land.OFF_SINCE] = state[:, Land.TIME] = np.nan
    state[:, Land.MODE] = STEER
    return state


@compiled(inline=True)
def wrap(angle: float) -> float:
    """The angle wrapped to (-pi, pi] [rad] (kinematics.wrap_angle)."""
    wrapped = angle - 2.0 * math.pi * np.rint(angle / (2.0 * math.pi))
    return math.pi if wrapped == -math.pi else wrapped


@compiled(inline=True)
def euler(qw: float, qx: float, qy: float, qz: float) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi) [rad] of a unit quaternion (kinematics.euler_from_quaternion)."""
    return (
        math.atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy)),
        math.asin(min(max(2.0 * (qw * qy - qz * qx), -1.0), 1.0)),
        math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)),
    )


@compiled(inline=True)
def _control(p: Array, x: Array, desired: Array, u: Array, s: Array, a: Array, b: Array, tau: Array, ks: Array) -> bool:
    """The law and the allocation for the state x (19) and the reference `desired` (3, 6) =
    [eta_d, eta_d_dot, eta_d_ddot]: u (8) = [T_L, T_R, b_L, b_R] before the gains and
    limits, then the wanted [X, Z, K, N]; True when the vehicle is near the allocation's
    singularity (|e3| < SINGULAR_E3), where the caller solves it by damped least squares. s, a, b,
    tau and ks (6 each) are scratch space: the sliding variable, the reference terms and the wrench."""
    phi, theta, psi = euler(x[3], x[4], x[5], x[6])
    uu, vv, ww, pp, qq, rr = x[7], x[8], x[9], x[10], x[11], x[12]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    tt = st / ct
    r00, r01, r02 = cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st
    r10, r11, r12 = sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf
    r20, r21, r22 = -st, ct * sf, ct * cf
    dphi = pp + sf * tt * qq + cf * tt * rr
    dtheta = cf * qq - sf * rr
    dpsi = (sf * qq + cf * rr) / ct
    eta_dot = (
        r00 * uu + r01 * vv + r02 * ww,
        r10 * uu + r11 * vv + r12 * ww,
        r20 * uu + r21 * vv + r22 * ww,
        dphi,
        dtheta,
        dpsi,
    )
    eta = (x[0], x[1], x[2], phi, theta, psi)
    for i in range(6):
        e = eta[i] - desired[0, i]
        if i in (3, 5):  # roll and yaw
            e = wrap(e)
        e_dot = eta_dot[i] - desired[1, i]
        lam = p[Col.LAMBDA + i]
        s[i] = e_dot + lam * e
        a[i] = desired[1, i] - lam * e
        b[i] = desired[2, i] - lam * e_dot
    vr0 = r00 * a[0] + r10 * a[1] + r20 * a[2]
    vr1 = r01 * a[0] + r11 * a[1] + r21 * a[2]
    vr2 = r02 * a[0] + r12 * a[1] + r22 * a[2]
    wr0, wr1, wr2 = a[3] - st * a[5], cf * a[4] + ct * sf * a[5], -sf * a[4] + ct * cf * a[5]
    sec2 = 1.0 / (ct * ct)
    t01 = cf * tt * dphi + sf * sec2 * dtheta
    t02 = -sf * tt * dphi + cf * sec2 * dtheta
    t21 = (cf * dphi + sf * tt * dtheta) / ct
    t22 = (-sf * dphi + cf * tt * dtheta) / ct
    ba3 = b[3] - (t01 * wr1 + t02 * wr2)
    ba4 = b[4] - (-sf * dphi * wr1 - cf * dphi * wr2)
    ba5 = b[5] - (t21 * wr1 + t22 * wr2)
    nu_r_dot = (
        r00 * b[0] + r10 * b[1] + r20 * b[2] - (qq * vr2 - rr * vr1),
        r01 * b[0] + r11 * b[1] + r21 * b[2] - (rr * vr0 - pp * vr2),
        r02 * b[0] + r12 * b[1] + r22 * b[2] - (pp * vr1 - qq * vr0),
        ba3 - st * ba5,
        cf * ba4 + ct * sf * ba5,
        -sf * ba4 + ct * cf * ba5,
    )
    # tau = M nu_r_dot + C(nu) nu_r + D(nu) nu + g(e) (VehicleModel.inverse_dynamics) - K s in the body
    m = p[Col.M]
    a1x, a1y, a1z = p[Col.ADDED] * uu, p[Col.ADDED + 1] * vv, p[Col.ADDED + 2] * ww
    a2x, a2y, a2z = p[Col.ADDED + 3] * pp, p[Col.ADDED + 4] * qq, p[Col.ADDED + 5] * rr
    ix, iy, iz = p[Col.INERTIA] * pp, p[Col.INERTIA + 1] * qq, p[Col.INERTIA + 2] * rr
    cx = (
        m * (qq * vr2 - rr * vr1) + (a1y * wr2 - a1z * wr1),
        m * (rr * vr0 - pp * vr2) + (a1z * wr0 - a1x * wr2),
        m * (pp * vr1 - qq * vr0) + (a1x * wr1 - a1y * wr0),
        (wr1 * iz - wr2 * iy) + (a1y * vr2 - a1z * vr1) + (a2y * wr2 - a2z * wr1),
        (wr2 * ix - wr0 * iz) + (a1z * vr0 - a1x * vr2) + (a2z * wr0 - a2x * wr2),
        (wr0 * iy - wr1 * ix) + (a1x * vr1 - a1y * vr0) + (a2x * wr1 - a2y * wr0),
    )
    nu = (uu, vv, ww, pp, qq, rr)
    for i in range(6):
        drag = (p[Col.QUADRATIC + i] * abs(nu[i]) + p[Col.LINEAR + i]) * nu[i]
        tau[i] = p[Col.MASS_DIAG + i] * nu_r_dot[i] + cx[i] - drag
    tau[3] += p[Col.BZ] * r21
    tau[4] -= p[Col.BZ] * r20
    for i in range(6):
        ks[i] = p[Col.K + i] * s[i]
    tau[0] -= r00 * ks[0] + r10 * ks[1] + r20 * ks[2]
    tau[1] -= r01 * ks[0] + r11 * ks[1] + r21 * ks[2]
    tau[2] -= r02 * ks[0] + r12 * ks[1] + r22 * ks[2]
    tau[3] -= ks[3]
    tau[4] -= sf * tt * ks[3] + cf * ks[4] + sf / ct * ks[5]
    tau[5] -= cf * tt * ks[3] - sf * ks[4] + cf / ct * ks[5]
    # the allocation: X, Z, K, N onto [T_L, T_R, b_L, b_R]
    e1, e3, d = -st, ct * cf, p[Col.D]
    ballast_sum = tau[2] / e3
    ballast_diff = tau[3] / (d * e3)
    thrust_sum = tau[0] - e1 * ballast_sum
    thrust_diff = tau[5] / d + e1 * ballast_diff
    u[0] = 0.5 * (thrust_sum - thrust_diff)
    u[1] = 0.5 * (thrust_sum + thrust_diff)
    u[2] = 0.5 * (ballast_sum + ballast_diff)
    u[3] = 0.5 * (ballast_sum - ballast_diff)
    u[4], u[5], u[6], u[7] = tau[0], tau[2], tau[3], tau[5]  # for the caller's damped solution
    return abs(e3) < SINGULAR_E3


@compiled(inline=True)
def land_wrap(angle: float) -> float:
    """land_law.wrap: the angle in (-pi, pi] [rad]."""
    return math.atan2(math.sin(angle), math.cos(angle))


@compiled(inline=True)
def _away_from_zero(value: float, smallest: float) -> float:
    """land_law._away_from_zero."""
    if abs(value) >= smallest:
        return value
    return -smallest if value < 0.0 else smallest


@compiled(inline=True)
def _land_reset(p: Array, state: Array) -> None:
    """GroundResponse.reset with LandLaw._prior of the state's mode and attitude: the sums zeroed."""
    lead = p[Col.LAND_LEAD]
    if state[Land.MODE] == CRAB:
        advance, sideways, turn = lead, 2.0 * math.pi * p[Col.LAND_BLADE_RADIUS], 0.0
    else:
        advance, sideways, turn = lead, 0.0, -lead / p[Col.LAND_HALF_TRACK]
    if state[Land.UNDER_ICE] != 0.0:  # GroundPrior.mirrored
        sideways, turn = -sideways, -turn
    state[Land.PRIOR], state[Land.PRIOR + 1], state[Land.PRIOR + 2] = advance, sideways, turn
    for i in range(5):
        state[Land.SUMS + i] = 0.0


@compiled(inline=True)
def _land_update(
    p: Array, state: Array, t: float, eta: Array, nu: Array, desired: Array, rates: Array
) -> tuple[bool, bool]:
    """Tracker._on_land and LandLaw.update of one cycle at t [s]: the rates [rev/s] into `rates`
    (2); (saturated left, right). eta (6) [m, rad] and nu (6) are the vehicle's, `desired` (3, 6)
    the reference [eta_d, eta_d_dot, eta_d_ddot]."""
    d0, d1, d5 = desired[0, 0], desired[0, 1], desired[0, 5]
    r0, r1, r5 = desired[1, 0], desired[1, 1], desired[1, 5]
    if p[Col.LAND_MODE] != 0.0:
        mode = p[Col.LAND_MODE]
    elif state[Land.CANNOT_TURN] != 0.0:  # LandLaw.choose
        mode = CRAB
    else:  # land_law.choose_mode
        c, s = math.cos(d5), math.sin(d5)
        along, across = c * r0 + s * r1, -s * r0 + c * r1
        mode = CRAB if abs(across) > abs(along) + 1e-6 else STEER
    upside_down = math.cos(eta[3]) * math.cos(eta[4]) < 0.0
    u, v, r = (nu[0], -nu[1], -nu[5]) if upside_down else (nu[0], nu[1], nu[5])
    dt = 0.0 if math.isnan(state[Land.TIME]) else t - state[Land.TIME]
    state[Land.TIME] = t
    n_left, n_right = state[Land.RATES], state[Land.RATES + 1]
    measured = False
    if mode != state[Land.MODE] or upside_down != (state[Land.UNDER_ICE] != 0.0):
        state[Land.MODE], state[Land.UNDER_ICE] = mode, 1.0 if upside_down else 0.0
        _land_reset(p, state)
    elif dt > 0.0:  # GroundResponse.update
        measured = True
        m, dd = 0.5 * (n_left + n_right), 0.5 * (n_left - n_right)
        decay = math.exp(-dt / p[Col.LAND_ESTIMATE_TIME])
        state[Land.SUMS] = decay * state[Land.SUMS] + dt * m * u
        state[Land.SUMS + 1] = decay * state[Land.SUMS + 1] + dt * m * m
        state[Land.SUMS + 2] = decay * state[Land.SUMS + 2] + dt * dd * v
        state[Land.SUMS + 3] = decay * state[Land.SUMS + 3] + dt * dd * r
        state[Land.SUMS + 4] = decay * state[Land.SUMS + 4] + dt * dd * dd
    w = p[Col.LAND_PRIOR_WEIGHT]
    advance = (state[Land.SUMS] + w * state[Land.PRIOR]) / (state[Land.SUMS + 1] + w)
    sideways = (state[Land.SUMS + 2] + w * state[Land.PRIOR + 1]) / (state[Land.SUMS + 4] + w)
    turn = (state[Land.SUMS + 3] + w * state[Land.PRIOR + 2]) / (state[Land.SUMS + 4] + w)
    lead = p[Col.LAND_LEAD]
    if measured and mode == STEER and abs(turn) < p[Col.LAND_TURN_MIN] * lead / p[Col.LAND_HALF_TRACK]:
        state[Land.CANNOT_TURN] = 1.0
    c, s = math.cos(eta[5]), math.sin(eta[5])
    dx, dy = d0 - eta[0], d1 - eta[1]
    e_x, e_y, e_psi = c * dx + s * dy, -s * dx + c * dy, land_wrap(d5 - eta[5])
    u_d = c * r0 + s * r1
    v_d = -s * r0 + c * r1
    u_star = u_d * math.cos(e_psi) + p[Col.LAND_K_ALONG] * e_x
    if mode == CRAB:
        v_star = v_d + p[Col.LAND_K_CRAB] * e_y
        difference = v_star / _away_from_zero(sideways, 0.05 * (2.0 * math.pi * p[Col.LAND_BLADE_RADIUS]))
    else:
        r_star = r5 + p[Col.LAND_K_HEADING] * math.sin(e_psi) + p[Col.LAND_K_LATERAL] * u_d * e_y
        difference = r_star / _away_from_zero(turn, 0.05 * (lead / p[Col.LAND_HALF_TRACK]))
    mean = u_star / _away_from_zero(advance, 0.05 * lead)
    wanted_left, wanted_right = mean + difference, mean - difference
    scale = min(1.0, p[Col.LAND_RATE_MAX] / max(abs(wanted_left), abs(wanted_right), 1e-12))
    step = p[Col.LAND_RATE_SLEW] * dt
    n_left += min(max(wanted_left * scale - n_left, -step), step)
    n_right += min(max(wanted_right * scale - n_right, -step), step)
    state[Land.RATES], state[Land.RATES + 1] = n_left, n_right
    rates[0], rates[1] = n_left, n_right
    return scale < 1.0 and wanted_left != 0.0, scale < 1.0 and wanted_right != 0.0


@compiled(inline=True)
def _on_land(p: Array, state: Array, t: float, medium: int, z: float, z_d: float, x: Array) -> bool:
    """Tracker.update's choice of the land law at t [s] for the medium (terrain.Medium), the
    vehicle's height z and the reference's z_d [m] (_on_the_ground, then _leaving), and
    LandLaw.start from the screws' measured rates x[15:17] when it takes over."""
    on_ground = False
    if medium in (GROUND, ICE, UNDER_ICE):
        state[Land.OFF_SINCE] = np.nan
        on_ground = True
    elif state[Land.ON_LAND] != 0.0:
        if math.isnan(state[Land.OFF_SINCE]):
            state[Land.OFF_SINCE] = t
        on_ground = t - state[Land.OFF_SINCE] < p[Col.LAND_HOLD_TIME]
    if on_ground:
        away = z - z_d if medium == UNDER_ICE else z_d - z
        on_ground = not away > p[Col.LAND_LEAVE_DISTANCE]
    if not on_ground:
        state[Land.ON_LAND] = 0.0
        return False
    if state[Land.ON_LAND] == 0.0:  # LandLaw.start: no jump
        state[Land.RATES], state[Land.RATES + 1] = x[15], x[16]
        state[Land.TIME] = np.nan
        state[Land.CANNOT_TURN] = 0.0
        _land_reset(p, state)
        state[Land.ON_LAND] = 1.0
    return True


@compiled(inline=True)
def medium(
    v: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    x: Array,
    out: Array,
    hydro: Array,
) -> int:
    """Simulator.medium of the state x (terrain.Medium): on the ground while a drive or the belly
    bears on it (ICE on a rigid one, UNDER_ICE below a sheet's mid-surface), else by the hull's
    volume under water. out (DERIVATIVE_ROWS) and hydro (STATE_ROWS) are scratch space."""
    if v[PlantCol.GROUND] != 0.0:
        zeros = np.zeros(4)
        column_derivative(v, centres, radii, lengths, bodies, x, zeros, 0.0, 0.0, 0.0, out, hydro)
        report = hydro[REPORT : REPORT + GROUND_REPORT]
        if report[0] != 0.0 or report[5] != 0.0 or report[10] > 0.0:
            if v[PlantCol.ICE] != 0.0 and x[2] < 0.5 * (v[PlantCol.ICE_TOP] + v[PlantCol.ICE_UNDERSIDE]):
                return UNDER_ICE
            offset = 0 if v[PlantCol.ICE] != 0.0 else _region_material(v, x[0], x[1], 0)
            return ICE if v[PlantCol.RIGID + offset] != 0.0 else GROUND
    if v[PlantCol.SURFACE] == 0.0:
        return WATER
    qw, qx, qy, qz = x[3], x[4], x[5], x[6]
    up0, up1, up2 = 2.0 * (qx * qz - qw * qy), 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy)
    fraction = immersion(v, centres, radii, lengths, bodies, x[2], up0, up1, up2)[3]
    return WATER if fraction >= 1.0 else SURFACE if fraction > 0.0 else AIR


_stat = Columns()


class Stat(enum.IntEnum):
    """The columns of a vehicle's row of the score accumulators (scoring.score's figures)."""

    SUM_SQ = _stat()  # the sum of the squared position errors [m^2]
    POS_MAX = _stat()  # [m]
    HEADING_MAX = _stat()  # [rad]
    PEAK = _stat(4)  # the largest |applied| of each drive [N]
    TILT = _stat(2)  # the largest |roll|, |pitch| [rad]
    SATURATED = _stat(4)  # the cycles the controller clipped each input
    CLIPPED = _stat(4)  # the cycles the plant clipped each command
    PITCH_ERROR_MAX = _stat()  # [rad]
    MASS_SATURATED = _stat()  # the cycles the sliding mass's set-point was clipped
    COUNT = _stat.count


@compiled(parallel=True)
def run_cycles(
    plant: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    ctrl: Array,
    limits: Array,
    actuators: Array,
    water: Array,
    x: Array,
    applied: Array,
    current: Array,
    draws: Array,
    desired: Array,
    poses: Array,
    times: Array,
    land: Array,
    horizontal: bool,
    initial_roll: float,
    step_last: bool,
    substeps: int,
    h: float,
    stats: Array,
    etas: Array,
    drives: Array,
    stopped: Flags,
    threads: int,
) -> None:
    """Control cycles of every vehicle, in place: each observed (scores into `stats` (N, Stat),
    and with `etas` (K, 6, N), `drives` (K, 4, N) of K cycles the pose and what the drives apply),
    controlled, then its plant stepped `substeps` RK4 steps of h [s] (all but the last cycle
    unless `step_last`), as run_closed_loop does one vehicle. Per vehicle j: the plant's rows of
    the plant tables (maarco_sim.model.batch_kernel), its controller's row of `ctrl` (Col), the
    plant's limits (4) [N], the actuators' time constants and rate limits (8) [s, N/s], the
    current's mean, sigma, time constant and column of `draws` (8) [m/s, s] (-1: it does not
    fluctuate), the state x (19), the actuators' output applied (4) [N] and the current's velocity
    (3) [m/s]. draws (steps, 3, F) are the normal draws of the F fluctuating vehicles, `desired`
    (K, 3, 6) the reference at each cycle, `poses` (K, 6) the scenario's pose for the scores and
    `times` (K) the cycles' times [s]; `land` (N, Land) is the land law's state of each vehicle.
    As scoring.score has them: the position error `horizontal` (on a world), the roll from the
    scenario's `initial_roll` [rad] (upside down under ice it starts at pi).
    A vehicle whose step is not finite is `stopped` (its state that before the step) and from then
    on left out (its kept poses nan)."""
    n = x.shape[1]
    threads = max(1, min(threads, n))
    for t in numba.prange(threads):
        _run_columns(
            plant,
            centres,
            radii,
            lengths,
            bodies,
            ctrl,
            limits,
            actuators,
            water,
            x,
            applied,
            current,
            draws,
            desired,
            poses,
            times,
            land,
            horizontal,
            initial_roll,
            step_last,
            substeps,
            h,
            stats,
            etas,
            drives,
            t * n // threads,
            (t + 1) * n // threads,
            stopped,
        )


@compiled()
def _run_columns(
    plant: Array,
    centres: Array,
    radii: Array,
    lengths: Array,
    bodies: Array,
    ctrl: Array,
    limits: Array,
    actuators: Array,
    water: Array,
    x: Array,
    applied: Array,
    current: Array,
    draws: Array,
    desired: Array,
    poses: Array,
    times: Array,
    land: Array,
    horizontal: bool,
    initial_roll: float,
    step_last: bool,
    substeps: int,
    h: float,
    stats: Array,
    etas: Array,
    drives: Array,
    first: int,
    end: int,
    stopped: Flags,
) -> None:
    """run_cycles of the columns first to end - 1."""
    cycles = poses.shape[0]
    keep = etas.shape[0] == cycles
    x0, xs, scratch = np.empty(STATE_ROWS), np.empty(STATE_ROWS), np.empty((SCRATCH_ROWS, STATE_ROWS))
    uj, s, a, b, tau, ks = np.empty(8), np.empty(6), np.empty(6), np.empty(6), np.empty(6), np.empty(6)
    app, command, cur, drive = np.empty(4), np.empty(4), np.empty(3), np.empty(4)
    eta, rates, out, hydro = np.empty(6), np.empty(2), np.empty(DERIVATIVE_ROWS), np.empty(STATE_ROWS)
    for j in range(first, end):
        if stopped[j]:
            if keep:
                etas[:, :, j], drives[:, :, j] = np.nan, np.nan
            continue
        v, c, r, ln, bd, p, w = plant[j], centres[j], radii[j], lengths[j], bodies[j], ctrl[j], water[j]
        for i in range(STATE_ROWS):
            x0[i] = x[i, j]
        for i in range(4):
            app[i] = applied[i, j]
        for i in range(3):
            cur[i] = current[i, j]
        slot = int(w[7])  # its column of the draws; -1: it does not fluctuate
        decay = math.exp(-h / w[6])
        spread = math.sqrt(1.0 - decay * decay)  # times sigma: the step's standard deviation
        step = 0
        for k in range(cycles):
            # observe, as scoring.score does from a run's series
            phi, theta, psi = euler(x0[3], x0[4], x0[5], x0[6])
            drive_applied(v, x0, cur, app, drive)
            dx, dy, dz = x0[0] - poses[k, 0], x0[1] - poses[k, 1], 0.0 if horizontal else x0[2] - poses[k, 2]
            position = math.sqrt(dx * dx + dy * dy + dz * dz)
            stats[j, Stat.SUM_SQ] += position * position
            stats[j, Stat.POS_MAX] = max(stats[j, Stat.POS_MAX], position)
            stats[j, Stat.HEADING_MAX] = max(stats[j, Stat.HEADING_MAX], abs(wrap(psi - poses[k, 5])))
            for i in range(4):
                stats[j, Stat.PEAK + i] = max(stats[j, Stat.PEAK + i], abs(drive[i]))
            stats[j, Stat.TILT] = max(stats[j, Stat.TILT], abs(wrap(phi - initial_roll)))
            stats[j, Stat.TILT + 1] = max(stats[j, Stat.TILT + 1], abs(theta))
            stats[j, Stat.PITCH_ERROR_MAX] = max(stats[j, Stat.PITCH_ERROR_MAX], abs(theta - poses[k, 4]))
            if keep:
                etas[k, 0, j], etas[k, 1, j], etas[k, 2, j] = x0[0], x0[1], x0[2]
                etas[k, 3, j], etas[k, 4, j], etas[k, 5, j] = phi, theta, psi
                for i in range(4):
                    drives[k, i, j] = drive[i]
            on_land = False
            if p[Col.LAND] != 0.0:  # the medium, and whether the land law drives (Tracker.update)
                where = medium(v, c, r, ln, bd, x0, out, hydro)
                on_land = _on_land(p, land[j], times[k], where, x0[2], desired[k, 0, 2], x0)
            if on_land:  # the land law's rates, the drums emptied (a DriveRateCommand, Simulator.command_rates)
                eta[0], eta[1], eta[2], eta[3], eta[4], eta[5] = x0[0], x0[1], x0[2], phi, theta, psi
                saturated = _land_update(p, land[j], times[k], eta, x0[7:13], desired[k], rates)
                n_max = v[PlantCol.N_MAX]
                for i in range(2):
                    stats[j, Stat.SATURATED + i] += saturated[i]
                    held = min(max(rates[i], -n_max), n_max)
                    stats[j, Stat.CLIPPED + i] += held != rates[i]
                    v[PlantCol.RATE_MODE + i], v[PlantCol.RATE_COMMAND + i] = 1.0, held
                    command[i] = 0.0
                for i in range(2, 4):
                    command[i] = min(max(p[Col.LIMITS + i], -limits[j, i]), limits[j, i])
                    stats[j, Stat.CLIPPED + i] += command[i] != p[Col.LIMITS + i]
            else:
                # control: the law, the allocation (damped near the singularity), the gains and limits
                if _control(p, x0, desired[k], uj, s, a, b, tau, ks):
                    _damped_allocation(p, phi, theta, uj)
                for i in range(4):
                    u = uj[i] / p[Col.GAINS + i]
                    held = min(max(u, -p[Col.LIMITS + i]), p[Col.LIMITS + i])
                    stats[j, Stat.SATURATED + i] += held != u
                    command[i] = min(max(held, -limits[j, i]), limits[j, i])
                    stats[j, Stat.CLIPPED + i] += command[i] != held
                if p[Col.LAND] != 0.0:  # the screws back on their thrusts' set-points (Simulator.command)
                    for i in range(2):
                        v[PlantCol.RATE_MODE + i], v[PlantCol.RATE_COMMAND + i] = 0.0, 0.0
            if p[Col.SLIDING_MASS] != 0.0 and on_land:  # the mass to the middle (the land law has no pitch channel)
                v[PlantCol.MASS_COMMAND] = 0.0
            elif p[Col.SLIDING_MASS] != 0.0:  # the pitch channel (allocation.SlidingMass), held by the plant's servo
                position, mass_saturated = _mass_position(p, tau[4], math.cos(theta) * math.cos(phi))
                v[PlantCol.MASS_COMMAND] = position
                stats[j, Stat.MASS_SATURATED] += mass_saturated
            if k == cycles - 1 and not step_last:
                break
            for _ in range(substeps):
                for i in range(4):
                    app[i] = _actuator(app[i], command[i], h, actuators[j, i], actuators[j, 4 + i])
                if not rk4_column(v, c, r, ln, bd, x0, app, h, cur[0], cur[1], cur[2], xs, scratch):
                    stopped[j] = True
                    break
                for i in range(STATE_ROWS):
                    x0[i] = xs[i]
                if slot >= 0:  # the current's Ornstein-Uhlenbeck step (Current.step)
                    for i in range(3):
                        cur[i] = w[i] + (cur[i] - w[i]) * decay + w[3 + i] * spread * draws[step, i, slot]
                step += 1
            if stopped[j]:
                if keep:
                    etas[k + 1 :, :, j], drives[k + 1 :, :, j] = np.nan, np.nan
                break
        for i in range(STATE_ROWS):
            x[i, j] = x0[i]
        for i in range(4):
            applied[i, j] = app[i]
        for i in range(3):
            current[i, j] = cur[i]


@compiled(inline=True)
def _mass_position(p: Array, moment: float, e3: float) -> tuple[float, bool]:
    """allocation.SlidingMass.position_for: (x_s [m] within the travel, clipped) for the pitch moment [N m]."""
    if abs(e3) < SINGULAR_E3:
        return 0.0, moment != 0.0
    wanted = moment / (p[Col.M_S] * p[Col.G] * e3)
    position: float = min(max(wanted, -p[Col.X_S_MAX]), p[Col.X_S_MAX])
    return position, position != wanted


@compiled(inline=True)
def _actuator(current: float, target: float, dt: float, time_constant: float, rate_limit: float) -> float:
    """Actuators.update of one input: the first-order lag toward the target, then the rate limit."""
    goal = target if time_constant == 0.0 else current + (target - current) * (1.0 - math.exp(-dt / time_constant))
    if rate_limit > 0.0:
        return current + min(max(goal - current, -rate_limit * dt), rate_limit * dt)
    return goal


_damped = compiled(inline=True)(damped_allocation)


@compiled()
def _damped_allocation(p: Array, phi: float, theta: float, u: Array) -> None:
    """allocation.allocate near the singularity: u[:4] from the wanted [X, Z, K, N] in u[4:8], by
    allocation.damped_allocation (the same function, compiled)."""
    ct = math.cos(theta)
    u[0], u[1], u[2], u[3] = _damped(u[4], u[5], u[6], u[7], -math.sin(theta), ct * math.cos(phi), p[Col.D])
