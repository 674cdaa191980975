"""The vehicle's sensors (ROS-free): IMU, pressure, depth, DVL, GPS, altimeter and ice range, sampled from the
simulated state on their own sim-time grids, with seeded noise.

Noise models (figures of the sim_node table, docs/parameters.md):
- white noise of density N [unit/sqrt(Hz)] sampled at rate f has sigma = N sqrt(f), whatever the
  integrator step;
- a bias is first-order Gauss-Markov with sigma_b and time constant tau, discretised exactly over
  the sample interval dt: b' = phi b + sigma_b sqrt(1 - phi^2) w, phi = exp(-dt / tau), starting
  from its stationary distribution, plus a constant turn-on bias;
- every sensor draws from its own stream of one seed, so the streams do not depend on each other
  and a run repeats bit for bit.

Frames: the IMU reports in imu_link (orientation of imu_link in the world, angular velocity, and
specific force, +g up at rest as REP-145 asks), the DVL the velocity over ground of its mount in
dvl_link while it has bottom lock (under water, the face it looks toward within its range: the
ground below, or an ice sheet's underside above a vehicle upside down under it; no reading
otherwise), the pressure sensor the absolute pressure at its port, depth the vehicle's z from that
sample (world frame), the GPS the antenna's latitude, longitude and altitude while it is above the
surface (NO_FIX underwater), the altimeter the range along its beam (its frame's x, REP-117) to
the nearest face it hits (a world's ground or an ice sheet's top or underside, not over a lead;
the sea floor), +inf when none is within its maximum range and -inf nearer than its minimum, and
the ice range likewise up its beam (on top of the console, looking up: to an ice sheet's
underside over an upright vehicle). The water surface is the plane z = surface_z of the world
frame.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import NamedTuple

import numpy as np

from maarco_sim.model.dynamics import VehicleModel
from maarco_sim.model.kinematics import quaternion_from_euler, rotation_from_quaternion
from maarco_sim.model.terrain import Surface

STREAMS = ("imu", "pressure", "depth", "dvl", "gps", "altimeter", "ice_range")  # MOUNTED of them have a frame
EARTH_RADIUS = 6_378_137.0  # WGS-84 equatorial radius [m], for the local tangent plane
UNKNOWN_VARIANCE = 1e6  # what a depth reading says of the axes it does not measure [m^2, rad^2]
NO_FIX, FIX = -1, 0  # sensor_msgs/NavSatStatus
COVARIANCE_DIAGONAL_KNOWN = 2  # sensor_msgs/NavSatFix
ULTRASOUND = 0  # sensor_msgs/Range: an acoustic altimeter


@dataclasses.dataclass(frozen=True)
class SensorConfig:
    """Rates [Hz], noise figures, mounts and environment of the sensor suite (the sim_node table)."""

    rates: Mapping[str, float]  # per STREAMS; 0 turns a sensor off
    mounts: Mapping[str, Sequence[float]]  # frames.SENSORS: [x, y, z, roll, pitch, yaw] in body
    noise: bool = True
    seed: int = 0
    surface_z: float = 2.0  # [m] in the world frame
    atmospheric_pressure: float = 101_325.0  # [Pa]
    orientation_sigma: float = 0.01  # [rad]
    gyro_noise_density: float = 3.4e-4  # [rad/s/sqrt(Hz)]
    gyro_bias_sigma: float = 3.9e-5  # [rad/s]
    gyro_bias_tau: float = 1000.0  # [s]
    gyro_turn_on_sigma: float = 8.7e-3  # [rad/s]
    accel_noise_density: float = 4e-3  # [m/s^2/sqrt(Hz)]
    accel_bias_sigma: float = 6e-3  # [m/s^2]
    accel_bias_tau: float = 300.0  # [s]
    accel_turn_on_sigma: float = 0.196  # [m/s^2]
    pressure_sigma: float = 20.0  # [Pa]
    dvl_sigma: float = 0.005  # [m/s]
    gps_sigma: float = 1.5  # [m] horizontal
    gps_datum: tuple[float, float] = (78.92, 11.93)  # latitude, longitude of the world origin [deg]
    altimeter_sigma: float = 0.01  # [m]
    altimeter_min_range: float = 0.05  # [m]
    altimeter_max_range: float = 30.0  # [m]
    altimeter_field_of_view: float = 0.17  # [rad] (about 10 degrees)
    ice_range_sigma: float = 0.01  # [m]: the upward sonar's, as the altimeter's
    ice_range_min_range: float = 0.05  # [m]
    ice_range_max_range: float = 30.0  # [m]
    ice_range_field_of_view: float = 0.17  # [rad]
    dvl_min_range: float = 0.3  # [m] of the ground below: nearer, no bottom lock
    dvl_max_range: float = 80.0  # [m] ... and further


class Reading(NamedTuple):
    """One sample: which sensor, its sim time [ns], and its values in the order its message
    carries them after the header (see `maarco_sim.conversions`)."""

    sensor: str
    time_ns: int
    values: tuple[float, ...]


class SensorSample(NamedTuple):
    """What a due sample needs: its sensor, time [ns], the state list x and applied u of that
    instant, and (the real vehicle) nu_dot there. Picklable: headless runs note samples in the
    simulator's process and compute their readings in the bag writer's."""

    sensor: str
    time_ns: int
    x: list[float]
    u: list[float]
    nu_dot: list[float] | None


class SampleSchedule:
    """When each sensor samples, on its own sim-time grid from the start: `observe` (a Simulator
    observer, called after each integrator step) notes the state of every sample that has come
    due, for SensorSuite.take to compute the readings from."""

    def __init__(
        self,
        rates: Mapping[str, float],
        start_time_ns: int,
        acceleration: Callable[[list[float], list[float]], list[float]] | None = None,
    ) -> None:
        """`rates` [Hz] per STREAMS (0: off); `acceleration(x, u)`: nu_dot of the real vehicle for
        the IMU, taken when the sample is noted (it depends on the water current of that instant)."""
        self.acceleration = acceleration
        self.period_ns = {s: round(1e9 / r) for s, r in rates.items() if r > 0}
        self.next_ns = {s: start_time_ns + period for s, period in self.period_ns.items()}
        self.pending: list[SensorSample] = []

    def observe(self, time_ns: int, x: list[float], u: list[float]) -> None:
        """After an integrator step ending at time_ns: note the state of what is due (stamped time_ns)."""
        for sensor, due in self.next_ns.items():
            if time_ns >= due:
                nu_dot = self.acceleration(x, u) if sensor == "imu" and self.acceleration is not None else None
                self.pending.append(SensorSample(sensor, time_ns, x, u, nu_dot))
                while self.next_ns[sensor] <= time_ns:
                    self.next_ns[sensor] += self.period_ns[sensor]

    def drain(self) -> list[SensorSample]:
        """The samples noted since the last drain, in the order they came due."""
        pending, self.pending = self.pending, []
        return pending


class _Normals:
    """Standard normal draws of one stream, taken in order from blocks drawn at once (numpy's
    per-call overhead is many times a draw)."""

    BLOCK = 4096

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.buffer: list[float] = []
        self.next = 0

    def take(self, count: int) -> list[float]:
        if self.next + count > len(self.buffer):
            self.buffer = self.buffer[self.next :] + self.rng.standard_normal(self.BLOCK).tolist()
            self.next = 0
        drawn = self.buffer[self.next : self.next + count]
        self.next += count
        return drawn


class _GaussMarkov:
    """A first-order Gauss-Markov bias per axis, with a constant turn-on part."""

    def __init__(self, normals: _Normals, sigma: float, tau: float, turn_on_sigma: float) -> None:
        self.sigma, self.tau = sigma, tau
        self.turn_on = [turn_on_sigma * n for n in normals.take(3)]
        self.value = [sigma * n for n in normals.take(3)]  # stationary start

    def advance(self, dt: float, draws: Sequence[float]) -> tuple[float, float, float]:
        """The bias after dt [s] (exact discretisation) with the three standard normal draws of
        this interval (the IMU takes each sample's draws from its stream at once), turn-on part
        included."""
        phi = math.exp(-max(dt, 0.0) / self.tau)
        gain = self.sigma * math.sqrt(1.0 - phi * phi)
        b0, b1, b2 = self.value
        self.value = [phi * b0 + gain * draws[0], phi * b1 + gain * draws[1], phi * b2 + gain * draws[2]]
        t0, t1, t2 = self.turn_on
        return (self.value[0] + t0, self.value[1] + t1, self.value[2] + t2)


Vector = tuple[float, float, float]
Matrix = tuple[Vector, Vector, Vector]


def _apply(m: Matrix, v: Sequence[float]) -> Vector:
    return (
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    )


def _apply_transposed(m: Matrix, v: Sequence[float]) -> Vector:
    return (
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    )


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a: Sequence[float], b: Sequence[float]) -> Vector:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _multiply(a: Sequence[float], b: Sequence[float]) -> tuple[float, float, float, float]:
    """Quaternion product a b, [w, x, y, z]."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


class SensorSuite:
    """Samples every sensor whose next sample time has come; `observe` is called by the simulator
    after each integrator step with the time, the state list [p, q, nu] and the applied u.
    Written in scalars: at 100 Hz the IMU is on the lockstep's critical path."""

    def __init__(
        self,
        model: VehicleModel,
        config: SensorConfig,
        start_time_ns: int,
        acceleration: Callable[[list[float], list[float]], list[float]] | None = None,
        grounds: Sequence[Surface] = (),
    ) -> None:
        """`acceleration(x, u)` gives nu_dot for the IMU when the plant is not the paper's model
        (the real vehicle's, maarco_sim.model.water_ballast); by default model.body_acceleration.
        `grounds`: the faces the altimeter and the DVL range to (a world's ground or an ice sheet's
        top and underside, the sea floor)."""
        self.model, self.config = model, config
        self.grounds = tuple(grounds)
        self.schedule = SampleSchedule(config.rates, start_time_ns, acceleration)
        streams = np.random.SeedSequence(config.seed).spawn(len(STREAMS))
        self.normals = {s: _Normals(np.random.default_rng(seq)) for s, seq in zip(STREAMS, streams, strict=True)}
        self.last_imu_ns = start_time_ns
        c = config
        imu = self.normals["imu"]
        self.gyro_bias = _GaussMarkov(imu, c.gyro_bias_sigma, c.gyro_bias_tau, c.gyro_turn_on_sigma)
        self.accel_bias = _GaussMarkov(imu, c.accel_bias_sigma, c.accel_bias_tau, c.accel_turn_on_sigma)
        self.mount_position: dict[str, Vector] = {s: (m[0], m[1], m[2]) for s, m in c.mounts.items()}
        self.mount_quaternion = {s: tuple(quaternion_from_euler(*m[3:]).tolist()) for s, m in c.mounts.items()}
        self.mount_rotation = {s: rotation_from_quaternion(q) for s, q in self.mount_quaternion.items()}
        self.samplers: dict[str, Callable[..., tuple[float, ...]]] = {s: getattr(self, f"_{s}") for s in STREAMS}
        rates = c.rates
        self.sigma_gyro = c.gyro_noise_density * math.sqrt(rates["imu"])
        self.sigma_accel = c.accel_noise_density * math.sqrt(rates["imu"])
        p = model.params
        self.depth_sigma = c.pressure_sigma / (p.rho * p.g)  # [m]: the pressure sigma through rho g

    # --- sampling -------------------------------------------------------------------------------
    def observe(self, time_ns: int, x: list[float], u: list[float]) -> None:
        """After an integrator step ending at time_ns: note the state of what is due (the suite's
        SampleSchedule). The readings are computed by `take`, off the simulator's critical path:
        sim_node publishes the odometry first."""
        self.schedule.observe(time_ns, x, u)

    def take(self, samples: Sequence[SensorSample] | None = None) -> list[Reading]:
        """The readings of `samples` (by default those the schedule noted since the last take), in
        the order they were sampled (each stream's noise drawn in its own order, so a reading does
        not depend on when it is taken)."""
        pending = self.schedule.drain() if samples is None else samples
        samplers = self.samplers
        readings = [Reading(s.sensor, s.time_ns, samplers[s.sensor](s.time_ns, s.x, s.u, s.nu_dot)) for s in pending]
        return [r for r in readings if r.values]  # (a DVL without bottom lock gives none)

    def _noise(self, sensor: str, sigma: float, count: int = 3) -> list[float]:
        return [sigma * n for n in self.normals[sensor].take(count)] if self.config.noise else [0.0] * count

    def _point(self, x: list[float], sensor: str, rotation: Matrix | None = None) -> Vector:
        """The world position of a sensor's mount (`rotation`: the body's, if already at hand)."""
        offset = _apply(rotation or rotation_from_quaternion(x[3:7]), self.mount_position[sensor])
        return (x[0] + offset[0], x[1] + offset[1], x[2] + offset[2])

    def _axis(self, rotation: Matrix, sensor: str, axis: Vector) -> Vector:
        """An axis of a sensor's frame (a beam, a boresight), in the world."""
        return _apply(rotation, _apply(self.mount_rotation[sensor], axis))

    def _imu(self, time_ns: int, x: list[float], u: list[float], nu_dot: list[float] | None) -> tuple[float, ...]:
        """Orientation, angular velocity and specific force in imu_link, with their noise. At 100 Hz it
        is most of the sensors' cost: its 15 draws per sample come from its stream in one take, in
        the order gyro bias, accelerometer bias, gyro and accelerometer white noise, orientation."""
        c = self.config
        dt = (time_ns - self.last_imu_ns) * 1e-9
        self.last_imu_ns = time_ns
        qw, qx, qy, qz = x[3:7]
        e1, e2, e3 = 2.0 * (qx * qz - qw * qy), 2.0 * (qy * qz + qw * qx), 1.0 - 2.0 * (qx * qx + qy * qy)  # R^T z
        nu = x[7:13]
        if nu_dot is None:  # the paper's model (the real vehicle's came with the sample)
            nu_dot = self.model.body_acceleration((e1, e2, e3), nu, u)
        v, w, w_dot = nu[:3], nu[3:], nu_dot[3:]
        r = self.mount_position["imu"]
        # specific force at the mount, body axes: a_CM + w x v + w_dot x r + w x (w x r) - g, -g = g e
        wv, wr, wwr = _cross(w, v), _cross(w_dot, r), _cross(w, _cross(w, r))
        g = self.model.params.g
        accel = (
            nu_dot[0] + wv[0] + wr[0] + wwr[0] + g * e1,
            nu_dot[1] + wv[1] + wr[1] + wwr[1] + g * e2,
            nu_dot[2] + wv[2] + wr[2] + wwr[2] + g * e3,
        )
        mount = self.mount_rotation["imu"]
        gyro, force = list(_apply_transposed(mount, w)), list(_apply_transposed(mount, accel))
        aw, ax, ay, az = _multiply(x[3:7], self.mount_quaternion["imu"])  # the mount's attitude in the world
        if c.noise:
            n = self.normals["imu"].take(15)
            gyro_bias, accel_bias = self.gyro_bias.advance(dt, n[0:3]), self.accel_bias.advance(dt, n[3:6])
            sg, sa, so = self.sigma_gyro, self.sigma_accel, c.orientation_sigma
            gyro = [gyro[i] + gyro_bias[i] + sg * n[6 + i] for i in range(3)]
            force = [force[i] + accel_bias[i] + sa * n[9 + i] for i in range(3)]
            d0, d1, d2 = so * n[12], so * n[13], so * n[14]  # a small rotation, in the sensor's axes
            angle = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if angle > 0.0:
                k = math.sin(angle / 2) / angle
                aw, ax, ay, az = _multiply((aw, ax, ay, az), (math.cos(angle / 2), k * d0, k * d1, k * d2))
        var_o, var_g, var_a = c.orientation_sigma**2, self.sigma_gyro**2, self.sigma_accel**2
        return (ax, ay, az, aw, *_diagonal(var_o), *gyro, *_diagonal(var_g), *force, *_diagonal(var_a))

    def _pressure_at_port(self, x: list[float]) -> float:
        p = self.model.params
        depth = max(0.0, self.config.surface_z - self._point(x, "pressure")[2])
        return self.config.atmospheric_pressure + p.rho * p.g * depth

    def _pressure(self, time_ns: int, x: list[float], u: list[float], _: object = None) -> tuple[float, ...]:
        measured = self._pressure_at_port(x) + self._noise("pressure", self.config.pressure_sigma, 1)[0]
        return (measured, self.config.pressure_sigma**2)

    def _depth(self, time_ns: int, x: list[float], u: list[float], _: object = None) -> tuple[float, ...]:
        """The vehicle's z from a pressure reading (the port's offset taken off at level attitude)."""
        p = self.model.params
        pressure = self._pressure_at_port(x) + self._noise("depth", self.config.pressure_sigma, 1)[0]
        depth = (pressure - self.config.atmospheric_pressure) / (p.rho * p.g)
        z = self.config.surface_z - depth - self.mount_position["pressure"][2]
        covariance = [0.0] * 36
        for i in range(6):
            covariance[7 * i] = UNKNOWN_VARIANCE
        covariance[14] = self.depth_sigma**2
        return (0.0, 0.0, z, 0.0, 0.0, 0.0, 1.0, *covariance)

    def _dvl(self, time_ns: int, x: list[float], u: list[float], _: object = None) -> tuple[float, ...]:
        """The velocity over ground of the mount, in dvl_link; () without bottom lock: out of the
        water, or the nearest ground below (a world's, the sea floor) outside [dvl_min_range,
        dvl_max_range]. With no ground at all the bottom is taken to be in range (the paper's twin)."""
        v, w = x[7:10], x[10:13]
        wr = _cross(w, self.mount_position["dvl"])
        velocity = _apply_transposed(self.mount_rotation["dvl"], (v[0] + wr[0], v[1] + wr[1], v[2] + wr[2]))
        noise = self._noise("dvl", self.config.dvl_sigma)  # (drawn every sample: the stream stays in step)
        if self.grounds and not self._bottom_lock(x):
            return ()
        covariance = [0.0] * 36
        for i in range(3):
            covariance[7 * i] = self.config.dvl_sigma**2
            covariance[7 * (i + 3)] = -1.0  # angular rates not measured (REP-145: -1 for unknown)
        return (*(a + n for a, n in zip(velocity, noise, strict=True)), 0.0, 0.0, 0.0, *covariance)

    def _bottom_lock(self, x: list[float]) -> bool:
        """The DVL's transducer is under water and the nearest face it looks toward (its boresight,
        dvl_link's -z, against the face's normal), not open there, lies within its range, measured
        along the face's normal (its four beams' common altitude): the ground below, or an ice
        sheet's underside when the vehicle is upside down under it."""
        c = self.config
        rotation = rotation_from_quaternion(x[3:7])
        mount = self._point(x, "dvl", rotation)
        if mount[2] >= c.surface_z:
            return False
        boresight = self._axis(rotation, "dvl", (0.0, 0.0, -1.0))
        altitudes = []
        for surface in self.grounds:
            face = surface.local(mount[0], mount[1])
            height = face.distance(mount)
            facing = _dot(face.normal(), boresight) < 0.0
            if height > 0.0 and facing and not face.open_at(mount[0], mount[1]):
                altitudes.append(height)
        return bool(altitudes) and c.dvl_min_range <= min(altitudes) <= c.dvl_max_range

    def _altimeter(self, time_ns: int, x: list[float], u: list[float], _: object = None) -> tuple[float, ...]:
        c = self.config
        fov, near, far = c.altimeter_field_of_view, c.altimeter_min_range, c.altimeter_max_range
        return self._range("altimeter", x, c.altimeter_sigma, near, far, fov)

    def _ice_range(self, time_ns: int, x: list[float], u: list[float], _: object = None) -> tuple[float, ...]:
        c = self.config
        fov, near, far = c.ice_range_field_of_view, c.ice_range_min_range, c.ice_range_max_range
        return self._range("ice_range", x, c.ice_range_sigma, near, far, fov)

    def _range(
        self, sensor: str, x: list[float], sigma: float, near: float, far: float, fov: float
    ) -> tuple[float, ...]:
        """A sonar's sensor_msgs/Range: along its beam (its frame's x) to the nearest face it meets,
        not where that is open (a lead); +inf beyond `far`, -inf nearer than `near` (REP-117)."""
        rotation = rotation_from_quaternion(x[3:7])
        origin = self._point(x, sensor, rotation)
        beam = self._axis(rotation, sensor, (1.0, 0.0, 0.0))
        nearest = math.inf
        for surface in self.grounds:
            face = surface.local(origin[0], origin[1])  # (a height map: its tangent plane under the sensor)
            height = face.distance(origin)  # on the face's side, along its normal
            closing = _dot(face.normal(), beam)  # d(height)/d(range)
            if height > 0.0 and closing < 0.0:
                reach = -height / closing
                if reach < nearest and not face.open_at(origin[0] + reach * beam[0], origin[1] + reach * beam[1]):
                    nearest = reach
        noise = self._noise(sensor, sigma, 1)[0]  # (drawn every sample: the stream stays in step)
        if nearest > far:
            measured = math.inf
        elif nearest < near:
            measured = -math.inf
        else:
            measured = nearest + noise
        return (ULTRASOUND, fov, near, far, measured, sigma**2)

    def _gps(self, time_ns: int, x: list[float], u: list[float], _: object = None) -> tuple[float, ...]:
        c = self.config
        antenna = self._point(x, "gps")
        if antenna[2] <= c.surface_z:
            return (NO_FIX, 1, math.nan, math.nan, math.nan, *([0.0] * 9), 0)
        east, north, _ = (a + n for a, n in zip(antenna, self._noise("gps", c.gps_sigma), strict=True))
        latitude0, longitude0 = c.gps_datum
        latitude = latitude0 + math.degrees(north / EARTH_RADIUS)
        longitude = longitude0 + math.degrees(east / (EARTH_RADIUS * math.cos(math.radians(latitude0))))
        altitude = antenna[2] - c.surface_z
        variance = c.gps_sigma**2
        return (
            FIX,
            1,
            latitude,
            longitude,
            altitude,
            variance,
            0.0,
            0.0,
            0.0,
            variance,
            0.0,
            0.0,
            0.0,
            (2 * c.gps_sigma) ** 2,
            COVARIANCE_DIAGONAL_KNOWN,
        )


def _diagonal(variance: float) -> tuple[float, ...]:
    return (variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance)
