"""The sensor models (no ROS): readings at rest, noise statistics against the configured figures,
advertised covariances, GPS under water and at the surface, seeds, and independence of the step."""

import dataclasses
import math
from collections.abc import Sequence

import numpy as np
import pytest

from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import quaternion_from_euler, rotation_from_quaternion
from maarco_sim.model.terrain import GroundPlane, GroundSettings, HeightMap, IceSheet, Lead, Surface
from maarco_sim.sensors import FIX, NO_FIX, Reading, SensorConfig, SensorSuite
from maarco_sim.settings import sensor_config
from maarco_sim.sim_config import SimConfig
from maarco_sim.simulator import Simulator

G = 9.81
DEFAULT = sensor_config(SimConfig())
WHITE_ONLY = dataclasses.replace(
    DEFAULT, gyro_bias_sigma=0.0, gyro_turn_on_sigma=0.0, accel_bias_sigma=0.0, accel_turn_on_sigma=0.0
)


def _readings(
    config: SensorConfig, seconds: float, pose: list[float] | None = None, dt: float = 0.005, ballast: float = 0.0
) -> dict[str, list[Reading]]:
    """The readings of `seconds` of sim time, the vehicle at rest (held by zero commands)."""
    model = VehicleModel()
    sim = Simulator(model, pose or [0.0] * 6, 1_000_000_000, integrator_dt=dt, cmd_timeout=1e9)
    sensors = SensorSuite(model, config, sim.time_ns)
    sim.observers.append(sensors.observe)
    sim.command([0.0, 0.0, ballast, ballast])
    for _ in range(round(seconds / 0.02)):
        sim.advance(20_000_000)
    by_sensor: dict[str, list[Reading]] = {}
    for reading in sensors.take():
        by_sensor.setdefault(reading.sensor, []).append(reading)
    return by_sensor


def _column(readings: list[Reading], index: int) -> np.ndarray:
    return np.array([r.values[index] for r in readings])


def test_at_rest_the_imu_reads_plus_g_up_and_the_pressure_its_depth() -> None:
    r = _readings(DEFAULT, 20.0)
    imu = r["imu"]
    assert len(imu) == 2000 and len(r["pressure"]) == 400 and len(r["dvl"]) == 160 and len(r["gps"]) == 20
    c = DEFAULT
    white = c.accel_noise_density * math.sqrt(c.rates["imu"])
    sigma_mean_z = math.sqrt(c.accel_turn_on_sigma**2 + c.accel_bias_sigma**2 + white**2 / len(imu))
    assert abs(_column(imu, 27).mean() - G) < 3 * sigma_mean_z  # linear_acceleration.z
    assert abs(_column(imu, 25).mean()) < 3 * sigma_mean_z and abs(_column(imu, 26).mean()) < 3 * sigma_mean_z
    pressure = _column(r["pressure"], 0)
    port_depth = c.surface_z - c.mounts["pressure"][2]  # the vehicle at z = 0, level
    expected = 101_325.0 + 1000.0 * G * port_depth
    assert np.all(np.abs(pressure - expected) < 5 * c.pressure_sigma)
    assert abs(pressure.mean() - expected) < 3 * c.pressure_sigma / math.sqrt(len(pressure))
    depth_z = _column(r["depth"], 2)
    assert abs(depth_z.mean()) < 3 * (c.pressure_sigma / (1000.0 * G)) / math.sqrt(len(depth_z))


def test_without_noise_the_readings_are_exact() -> None:
    r = _readings(dataclasses.replace(DEFAULT, noise=False), 1.0)
    np.testing.assert_allclose([r["imu"][-1].values[i] for i in (25, 26, 27)], [0.0, 0.0, G], atol=1e-9)
    np.testing.assert_allclose([r["imu"][-1].values[i] for i in (0, 1, 2, 3)], [0.0, 0.0, 0.0, 1.0], atol=1e-12)
    assert r["pressure"][-1].values[0] == pytest.approx(101_325.0 + 1000.0 * G * (2.0 - 0.06))
    assert r["dvl"][-1].values[:3] == (0.0, 0.0, 0.0)


def test_sample_variances_match_the_configured_noise_and_the_advertised_covariances() -> None:
    r = _readings(WHITE_ONLY, 100.0)
    c = WHITE_ONLY
    imu = r["imu"]
    gyro_var = (c.gyro_noise_density * math.sqrt(c.rates["imu"])) ** 2
    accel_var = (c.accel_noise_density * math.sqrt(c.rates["imu"])) ** 2
    # Imu values: orientation 0-3, its covariance 4-12, angular velocity 13-15, its covariance 16-24,
    # linear acceleration 25-27, its covariance 28-36.
    for index, variance in ((13, gyro_var), (14, gyro_var), (15, gyro_var), (25, accel_var), (26, accel_var)):
        assert _column(imu, index).var() == pytest.approx(variance, rel=0.06), index  # N = 10,000: about 1.4 %
    first = imu[0].values
    assert first[4] == pytest.approx(c.orientation_sigma**2)  # orientation_covariance[0]
    assert (first[16], first[20], first[24]) == pytest.approx((gyro_var,) * 3)  # angular_velocity_covariance
    assert (first[28], first[32], first[36]) == pytest.approx((accel_var,) * 3)  # linear_acceleration_covariance
    pressure = r["pressure"]
    assert _column(pressure, 0).var() == pytest.approx(c.pressure_sigma**2, rel=0.15)  # N = 2,000
    assert pressure[0].values[1] == c.pressure_sigma**2
    dvl = r["dvl"]
    assert _column(dvl, 0).var() == pytest.approx(c.dvl_sigma**2, rel=0.2)  # N = 800
    assert dvl[0].values[6] == pytest.approx(c.dvl_sigma**2)  # covariance[0]
    depth = r["depth"][0].values
    assert depth[7 + 14] == pytest.approx((c.pressure_sigma / (1000.0 * G)) ** 2)  # z's variance
    assert depth[7 + 0] >= 1e6  # x: not measured
    angles = [2 * math.acos(min(1.0, abs(r.values[3]))) for r in imu]  # the orientation noise's angle
    assert math.sqrt(np.mean(np.square(angles)) / 3) == pytest.approx(c.orientation_sigma, rel=0.05)


def test_gps_has_no_fix_under_water_and_a_fix_at_the_surface() -> None:
    deep = _readings(DEFAULT, 3.0)["gps"]
    assert all(r.values[0] == NO_FIX and math.isnan(r.values[2]) for r in deep)
    floating = _readings(DEFAULT, 3.0, pose=[0.0, 0.0, 2.0, 0.0, 0.0, 0.0])["gps"]  # antenna 0.2 m above
    assert all(r.values[0] == FIX for r in floating)
    latitude, longitude = np.mean([r.values[2] for r in floating]), np.mean([r.values[3] for r in floating])
    assert latitude == pytest.approx(78.92, abs=1e-4) and longitude == pytest.approx(11.93, abs=1e-4)


def test_a_seed_repeats_a_run_and_another_seed_does_not() -> None:
    a, b = _readings(DEFAULT, 1.0), _readings(DEFAULT, 1.0)
    c = _readings(dataclasses.replace(DEFAULT, seed=7), 1.0)
    assert a == b and a["imu"] != c["imu"]


def test_noise_per_sample_does_not_depend_on_the_integrator_step() -> None:
    fine, coarse = _readings(WHITE_ONLY, 20.0, dt=0.0025), _readings(WHITE_ONLY, 20.0, dt=0.005)
    assert len(fine["imu"]) == len(coarse["imu"]) == 2000
    assert [r.time_ns for r in fine["imu"]] == [r.time_ns for r in coarse["imu"]]
    assert _column(fine["imu"], 13).std() == pytest.approx(_column(coarse["imu"], 13).std(), rel=0.1)


def _altimeter(
    pose: list[float], grounds: Sequence[Surface], config: SensorConfig = DEFAULT, sensor: str = "altimeter"
) -> list[float]:
    """The altimeter's (or the ice range's) ranges over 2 s (20 samples at 10 Hz), the vehicle's
    state held at `pose`."""
    model = VehicleModel()
    sim = Simulator(model, pose, 1_000_000_000, integrator_dt=0.005, cmd_timeout=1e9)
    sensors = SensorSuite(model, config, sim.time_ns, grounds=grounds)
    x = [*pose[:3], *quaternion_from_euler(*pose[3:]).tolist(), *([0.0] * 6)]
    ranges = []
    for k in range(1, 21):
        sensors.observe(1_000_000_000 + k * 100_000_000, x, [0.0] * 4)
    for reading in sensors.take():
        if reading.sensor == sensor:
            assert reading.values[:4] == pytest.approx((0, getattr(config, f"{sensor}_field_of_view"), 0.05, 30.0))
            assert reading.values[5] == pytest.approx(getattr(config, f"{sensor}_sigma") ** 2)
            ranges.append(reading.values[4])
    return ranges


def test_over_a_height_map_the_altimeter_ranges_to_its_tangent_plane_under_the_sensor() -> None:
    """Level, over a height map: the mount's height above the tangent plane of the ground under it."""
    exact = dataclasses.replace(DEFAULT, noise=False)
    shape = HeightMap(
        (-2.0, -2.0), 1.0, tuple(tuple(-2.0 + 0.1 * i + 0.05 * j * j for i in range(5)) for j in range(5))
    )
    mount = exact.mounts["altimeter"]
    ranges = _altimeter([0.3, 0.2, 1.0, 0.0, 0.0, 0.0], [shape], exact)
    under = shape.local(0.3 + mount[0], 0.2 + mount[1])
    expected = under.distance((0.3 + mount[0], 0.2 + mount[1], 1.0 + mount[2])) / under.normal()[2]
    assert ranges == pytest.approx([expected] * 20, abs=1e-12)


def test_the_altimeter_ranges_down_its_beam_to_the_ground_plane_it_meets() -> None:
    """Level over a level floor: the mount's height above it; pitched nose down by 0.2 rad over a
    10 % slope rising ahead: the slant range of the closed form; with no ground within 30 m +inf,
    nearer than 5 cm -inf (REP-117)."""
    exact = dataclasses.replace(DEFAULT, noise=False)
    mount = exact.mounts["altimeter"]
    level = _altimeter([0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [GroundPlane(-2.0)], exact)
    assert len(level) == 20 and level == pytest.approx([3.0 + mount[2]] * 20, abs=1e-12)
    pitch, slope = 0.2, 0.1
    ranges = _altimeter([0.0, 0.0, 1.0, 0.0, pitch, 0.0], [GroundPlane(-2.0, (slope, 0.0))], exact)
    rotation = np.array(rotation_from_quaternion(quaternion_from_euler(0.0, pitch, 0.0)))
    origin = np.array([0.0, 0.0, 1.0]) + rotation @ np.array(mount[:3])
    beam = rotation @ np.array([0.0, 0.0, -1.0])  # the mount's x is body -z
    closed_form = (origin[2] + 2.0 - slope * origin[0]) / (slope * beam[0] - beam[2])
    assert ranges == pytest.approx([closed_form] * 20, abs=1e-12)
    assert _altimeter([0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [GroundPlane(-40.0)], exact) == [math.inf] * 20
    assert _altimeter([0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [], exact) == [math.inf] * 20
    assert _altimeter([0.0, 0.0, -1.89, 0.0, 0.0, 0.0], [GroundPlane(-2.0)], exact) == [-math.inf] * 20  # 3 cm
    noisy = np.array(_altimeter([0.0, 0.0, 1.0, 0.0, 0.0, 0.0], [GroundPlane(-2.0)]))
    assert np.all(np.abs(noisy - (3.0 + mount[2])) < 5 * DEFAULT.altimeter_sigma) and np.std(noisy) > 0


def _dvl_count(pose: list[float], grounds: Sequence[Surface], config: SensorConfig = DEFAULT) -> int:
    """How many DVL readings 2 s give (16 at 8 Hz with bottom lock), the vehicle held at `pose`."""
    sensors = SensorSuite(VehicleModel(), config, 1_000_000_000, grounds=grounds)
    x = [*pose[:3], *quaternion_from_euler(*pose[3:]).tolist(), 0.1, *([0.0] * 5)]
    for k in range(1, 41):
        sensors.observe(1_000_000_000 + k * 50_000_000, x, [0.0] * 4)
    return sum(reading.sensor == "dvl" for reading in sensors.take())


def test_the_dvl_reads_only_with_bottom_lock_under_water_and_within_its_range() -> None:
    """surface_z 2 m; the DVL 8 cm below the CM. With no ground at all it always reads (the
    paper's twin); over a floor it reads within 0.3-80 m of it, along the floor's normal on a slope,
    and never out of the water (on land)."""
    z_mount = DEFAULT.mounts["dvl"][2]
    assert _dvl_count([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], []) == 16
    assert _dvl_count([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [GroundPlane(-10.0)]) == 16
    assert _dvl_count([0.0, 0.0, -10.0 + 0.29 - z_mount, 0.0, 0.0, 0.0], [GroundPlane(-10.0)]) == 0  # too near
    assert _dvl_count([0.0, 0.0, -10.0 + 0.31 - z_mount, 0.0, 0.0, 0.0], [GroundPlane(-10.0)]) == 16
    assert _dvl_count([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [GroundPlane(-90.0)]) == 0  # beyond 80 m
    assert _dvl_count([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [GroundPlane(-90.0), GroundPlane(-20.0)]) == 16  # the nearer
    slope = 0.5  # 80.5 m below along z, 72 m along the normal: in range
    assert _dvl_count([0.0, 0.0, -80.5 - z_mount, 0.0, 0.0, 0.0], [GroundPlane(-161.0, (slope, 0.0))]) == 16
    assert _dvl_count([0.0, 0.0, 3.0, 0.0, 0.0, 0.0], [GroundPlane(0.0)]) == 0  # on land: out of the water


def test_over_and_under_an_ice_sheet_the_altimeter_and_the_dvl_see_its_faces_but_not_through_its_leads() -> None:
    """surface_z 2 m, a sheet 0.5 m thick in water of 1000 kg/m^3 with a lead of radius 1 m at
    x = 10, the sea floor at -20 m. Upright over the sheet the altimeter ranges to its top, over the
    lead through it to the floor; upside down under the sheet (its beam then up) to the underside,
    and the DVL, looking up, locks on it, but not under the lead; upright under the sheet the DVL
    looks down, to the floor."""
    exact = dataclasses.replace(DEFAULT, noise=False)
    sheet = IceSheet(0.5, 2.0, 1000.0, (Lead((10.0, 0.0), 1.0),))
    ice = GroundSettings(sheet=sheet).faces()
    faces = [*ice, GroundPlane(-20.0)]
    altimeter_z, dvl_z = exact.mounts["altimeter"][2], exact.mounts["dvl"][2]  # in base_link
    over = _altimeter([0.0, 0.0, 3.0, 0.0, 0.0, 0.0], faces, exact)
    assert over == pytest.approx([3.0 + altimeter_z - sheet.top] * 20, abs=1e-12)
    through = _altimeter([10.0, 0.0, 3.0, 0.0, 0.0, 0.0], faces, exact)
    assert through == pytest.approx([3.0 + altimeter_z + 20.0] * 20, abs=1e-12)
    upside_down = _altimeter([0.0, 0.0, 1.0, math.pi, 0.0, 0.0], faces, exact)
    assert upside_down == pytest.approx([sheet.underside - (1.0 - altimeter_z)] * 20, abs=1e-12)
    assert _dvl_count([0.0, 0.0, 0.5, math.pi, 0.0, 0.0], faces) == 16  # on the underside, 1 m above
    assert sheet.underside - (0.5 - dvl_z) > DEFAULT.dvl_min_range
    assert _dvl_count([10.0, 0.0, 0.5, math.pi, 0.0, 0.0], faces) == 0  # under the lead: open water above
    assert _dvl_count([0.0, 0.0, 0.5, 0.0, 0.0, 0.0], faces) == 16  # upright: the floor
    assert _dvl_count([0.0, 0.0, 0.5, 0.0, 0.0, 0.0], ice) == 0  # ... and without one, nothing below


def test_the_ice_range_looks_up_to_an_ice_sheets_underside() -> None:
    """Its sonar on top of the console, its beam up: upright under the sheet, the range to the
    underside; under a lead or in open water +inf; upside down its beam looks down, to the floor."""
    exact = dataclasses.replace(DEFAULT, noise=False)
    sheet = IceSheet(0.5, 2.0, 1000.0, (Lead((10.0, 0.0), 1.0),))
    faces = [*GroundSettings(sheet=sheet).faces(), GroundPlane(-20.0)]
    mount = exact.mounts["ice_range"][2]

    def ranges(pose: list[float], grounds: Sequence[Surface]) -> list[float]:
        return _altimeter(pose, grounds, exact, "ice_range")

    assert ranges([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], faces) == pytest.approx([sheet.underside - mount] * 20, abs=1e-12)
    assert ranges([10.0, 0.0, 0.0, 0.0, 0.0, 0.0], faces) == [math.inf] * 20  # the lead: open water above
    assert ranges([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [GroundPlane(-20.0)]) == [math.inf] * 20
    assert ranges([0.0, 0.0, 0.0, math.pi, 0.0, 0.0], faces) == pytest.approx([20.0 - mount] * 20, abs=1e-12)


def test_the_recorder_waits_for_the_dvls_last_sample_only_where_it_cannot_lose_its_lock() -> None:
    """The run's end: each sensor's last sample on its grid, but the DVL's only with no ground
    below it at all (a world or a sea floor can take its bottom lock, and then its last sample)."""
    from maarco_bringup_scripts.orchestrator import last_sensor_samples

    def topics(config: SimConfig) -> set[str]:
        return {entry.split("=")[0] for entry in last_sensor_samples(config, 3.0)}

    assert "/maarco/dvl/twist" in topics(SimConfig()) and "/maarco/imu/data" in topics(SimConfig())
    assert "/maarco/dvl/twist" not in topics(dataclasses.replace(SimConfig(), sea_floor_depth=10.0))
    assert "/maarco/dvl/twist" not in topics(dataclasses.replace(SimConfig(), world="snowfield.yaml"))
