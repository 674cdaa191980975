"""MAARCO on the ground (docs/terrain.md) against closed forms computed here: Bekker's sinkage, the
screws' no-slip speeds, the frictionless ground, the slope's limit, Wong's traction law under a
pull, and the energy balance with the motors' work; and the compiled contact against its slow
reference (ground_contact.GroundContact). No ROS."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.batch import BatchModel, CompiledVehicle
from maarco_sim.model.batch_kernel import STATE_ROWS, Col
from maarco_sim.model.ground_contact import arc_integral, arc_integral_exact, arc_table, mobilised, tow_pull
from maarco_sim.model.ground_layout import SHEAR_ROW
from maarco_sim.model.kinematics import rotation_from_quaternion
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.screw_drives import ScrewSettings
from maarco_sim.model.terrain import (
    MATERIALS,
    GroundPlane,
    GroundSettings,
    HeightMap,
    IceSheet,
    Lead,
    Material,
    Medium,
    Region,
)
from maarco_sim.model.water_ballast import ReferenceVehicle, SurfaceSettings, WaterBallastModel
from maarco_sim.simulator import NO_CONTACT, Simulator

LAND = VehicleParams(drive_mount_z=-0.05)  # the drives under the console, the blades below the belly
SCREWS = ScrewSettings()
DRY = SurfaceSettings(surface_z=-100.0)  # no water near
STEP = 0.005  # [s]
SURFACE_Z = 2.0  # the water's surface under an ice sheet [m]
RADIUS = LAND.r_hd + LAND.blade_height  # the blades' tips [m]
TIPS = -LAND.drive_mount_z + RADIUS  # the blades' tips above the CM upside down (near the console's centre) [m]
BLADE = math.hypot(SCREWS.lead, 2.0 * math.pi * RADIUS)  # |p a + 2 pi R e_c| per revolution [m]
ALONG, ACROSS = SCREWS.lead / BLADE, 2.0 * math.pi * RADIUS / BLADE  # |a . t|, |a . b|
# a strong ground: sandy loam's stiffness, very cohesive, shearing within 2 mm, the blades sliding easily
STRONG = Material("strong", 0.7, 5.27e3, 1.515e6, 2.0e5, math.radians(40.0), 0.002, 0.05)


def _vehicle(
    material: Material, slope: tuple[float, float] = (0.0, 0.0), params: VehicleParams = LAND, z0: float = 0.0
):
    ground = GroundSettings(GroundPlane(z0, slope), material)
    realism = RealismSettings(water_ballast=True, surface=DRY, screws=SCREWS, ground=ground)
    return CompiledVehicle(VehicleModel(params), realism), realism


def _settle(vehicle: CompiledVehicle, x: np.ndarray, seconds: float) -> np.ndarray:
    for _ in range(round(seconds / STEP)):
        x = vehicle.step(x, np.zeros(4), STEP, np.zeros(3))
    return x


def _on_the_ground(vehicle: CompiledVehicle, slope: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """The vehicle set down on the ground, facing +x (up a slope along x), its screws held still
    by their motors (rate 0: a zero thrust would let them turn freely), settled for 3 s."""
    vehicle.set_rate_commands((0.0, 0.0))
    pitch = -math.atan(slope[0])  # nose up the slope
    x = vehicle.initial_state(np.array([0.0, 0.0, 0.0665, 0.0, pitch, 0.0]), np.zeros(6))
    return _settle(vehicle, x, 3.0)


def _weight(params: VehicleParams = LAND) -> float:
    return VehicleModel(params).coeff.m_T * params.g


def _reference(realism: RealismSettings) -> tuple[VehicleModel, ReferenceVehicle]:
    """The land vehicle's slow reference (water_ballast.ReferenceVehicle) with these effects."""
    model = VehicleModel(LAND)
    plant = WaterBallastModel(model, realism.pumps, True, realism.surface, SCREWS, None, None, realism.ground)
    return model, ReferenceVehicle(plant)


def _holds_to_its_reference(
    vehicle: CompiledVehicle,
    slow: tuple[VehicleModel, ReferenceVehicle],
    rng: np.random.Generator,
    eta: np.ndarray,
) -> np.ndarray:
    """At eta, with velocities, screw rates and shear states drawn from rng (in that order): the
    kernel's derivative is the reference's (`slow`, from _reference, made once) to rounding.
    Returns the state."""
    model, reference = slow
    x = vehicle.initial_state(eta, rng.normal(0.0, 0.1, 6))
    x[15:17] = rng.normal(0.0, 2.0, 2)
    x[SHEAR_ROW:] = rng.normal(0.0, 0.003, STATE_ROWS - SHEAR_ROW)
    u = np.array([1.0, 2.0, 0.1, -0.1])
    compiled = vehicle.derivative(x, u, np.zeros(3))
    expected = np.array(reference.derivative(x.tolist(), list(model.produced(u.tolist())), (0.0, 0.0, 0.0)))
    np.testing.assert_allclose(compiled, expected, rtol=1e-12, atol=1e-12)
    return x


def _on_a_sheet(
    sheet: IceSheet, material: str = "ice", empty: bool = False, underside: str | None = None
) -> RealismSettings:
    """The land vehicle's effects with an ice sheet for its ground, on the water at SURFACE_Z:
    its top of `material`, its underside of `underside` (the same if None); `empty`: its drums
    (else half full)."""
    ground = GroundSettings(
        material=MATERIALS[material], sheet=sheet, underside_material=underside and MATERIALS[underside]
    )
    return RealismSettings(
        water_ballast=True,
        initial_fill=(0.0, 0.0) if empty else (0.5, 0.5),
        surface=SurfaceSettings(surface_z=SURFACE_Z),
        screws=SCREWS,
        ground=ground,
    )


@pytest.mark.parametrize("under", [False, True])
def test_the_compiled_contact_is_its_reference_on_an_ice_sheet_and_over_its_leads(under: bool) -> None:
    """On the sheet's top (snow on its ice), and upside down against its underside (the ice),
    with a lead under part of the drives: the kernel's derivative is the reference's to rounding."""
    sheet = IceSheet(0.5, SURFACE_Z, LAND.rho, (Lead((0.1, -0.1), 0.12), Lead((3.0, 3.0), 1.0)))
    realism = _on_a_sheet(sheet, "snow", underside="ice")
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    rng, slow = np.random.default_rng(11), _reference(realism)
    touching = 0
    for _ in range(20):
        z = sheet.underside - TIPS + rng.uniform(-0.01, 0.02) if under else sheet.top + rng.uniform(0.03, 0.08)
        roll = math.pi + rng.normal(0.0, 0.05) if under else rng.normal(0.0, 0.05)
        eta = np.array([0.1, -0.2, z, roll, rng.normal(0.0, 0.05), rng.normal(0.0, 1.0)])
        report = vehicle.ground_report(_holds_to_its_reference(vehicle, slow, rng, eta))
        touching += int(report[0] + report[5])
    assert 5 < touching < 40  # some drives touch, some are over the lead or off the face


def test_the_compiled_contact_is_its_reference_on_a_leads_sloping_edge() -> None:
    """A lead with an edge 0.3 m wide, the vehicle's segments on its cone, on the top beyond it
    and over the open water inside it: the kernel's derivative is the reference's to rounding."""
    sheet = IceSheet(0.3, SURFACE_Z, LAND.rho, (Lead((0.1, LAND.d_hd), 0.5), Lead((3.0, 3.0), 1.0)), edge_width=0.3)
    realism = _on_a_sheet(sheet, "snow")
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    rng, slow = np.random.default_rng(5), _reference(realism)
    planes = set()
    for _ in range(30):
        eta = np.array([*rng.uniform(-0.15, 0.15, 2), sheet.top + rng.uniform(-0.12, 0.06), *rng.normal(0.0, 0.1, 3)])
        x = _holds_to_its_reference(vehicle, slow, rng, eta)
        for along in (-0.1, 0.1):
            for side in (LAND.d_hd, -LAND.d_hd):
                plane = sheet.contact_plane(True, x[0] + along, x[1] + side)
                planes.add("open" if plane is None else "top" if plane.g == (0.0, 0.0, 1.0) else "edge")
    assert planes == {"open", "top", "edge"}


def _bumps(spacing: float = 0.25) -> HeightMap:
    """A bumpy 9 x 7 height map around the origin: a ridge across x and a hollow [m]."""
    heights = tuple(
        tuple(0.04 * math.sin(1.7 * i) + 0.03 * math.cos(2.3 * j) + 0.02 * i for i in range(9)) for j in range(7)
    )
    return HeightMap((-1.0, -0.75), spacing, heights)


def _on_a_heightmap(shape: HeightMap, material: str) -> RealismSettings:
    ground = GroundSettings(material=MATERIALS[material], heightmap=shape)
    return RealismSettings(water_ballast=True, surface=DRY, screws=SCREWS, ground=ground)


@pytest.mark.parametrize("name", ["sandy_loam", "ice"])
def test_the_compiled_contact_is_its_reference_on_a_height_map(name: str) -> None:
    """Each contact on the tangent plane of a bumpy height map under it, some beyond the grid's
    edge: the kernel's derivative is the reference's to rounding."""
    shape = _bumps()
    realism = _on_a_heightmap(shape, name)
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    rng, slow = np.random.default_rng(3), _reference(realism)
    touching = 0
    for _ in range(20):
        x, y = rng.uniform(-0.9, 1.2), rng.uniform(-0.9, 0.9)
        z = shape.height(x, y) + rng.uniform(0.03, 0.08)
        eta = np.array([x, y, z, *rng.normal(0.0, 0.1, 2), rng.normal(0.0, 1.0)])
        report = vehicle.ground_report(_holds_to_its_reference(vehicle, slow, rng, eta))
        touching += int(report[0] + report[5])
    assert touching > 5


SNOW_PATCH = Region(((0.05, -1.0), (2.0, -1.0), (2.0, 1.0), (0.05, 1.0)), MATERIALS["snow"])  # ahead, x > 0.05
ICE_WEDGE = Region(((-1.0, 0.0), (-0.1, -0.9), (-1.0, -0.9)), MATERIALS["ice"])  # behind, to the right


def _with_regions(slope: tuple[float, float] = (0.0, 0.0)) -> RealismSettings:
    ground = GroundSettings(GroundPlane(0.0, slope), MATERIALS["sandy_loam"], regions=(SNOW_PATCH, ICE_WEDGE))
    return RealismSettings(water_ballast=True, surface=DRY, screws=SCREWS, ground=ground)


def test_the_compiled_contact_is_its_reference_across_regions_of_other_materials() -> None:
    """Sandy loam with a snow patch ahead and an ice wedge behind: the segments on either side of
    the regions' edges, each of its own material; the kernel's derivative is the reference's."""
    realism = _with_regions((0.05, 0.0))
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    rng, slow = np.random.default_rng(4), _reference(realism)
    seen = set()
    for _ in range(30):
        eta = np.array(
            [*rng.uniform(-0.6, 0.3, 2), rng.uniform(0.03, 0.07), *rng.normal(0.0, 0.05, 2), rng.normal(0.0, 0.5)]
        )
        x = _holds_to_its_reference(vehicle, slow, rng, eta)
        for along in (-0.1, 0.1):
            for side in (LAND.d_hd, -LAND.d_hd):
                seen.add(realism.ground.material_at(x[2], x[0] + along, x[1] + side).name)
    assert seen == {"sandy_loam", "snow", "ice"}


def test_driving_from_sand_onto_a_snow_patch_the_drums_sink_into_the_snow_and_the_medium_follows() -> None:
    """On sandy loam the drums sink under a millimetre; driven ahead onto the snow patch they sink
    centimetres, as on a snowfield; over the ice wedge the simulator says ICE."""
    realism = _with_regions()
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    vehicle.set_rate_commands((0.0, 0.0))
    x = vehicle.initial_state(np.array([-0.5, 0.0, 0.0665, 0.0, 0.0, 0.0]), np.zeros(6))
    x = _settle(vehicle, x, 2.0)
    on_sand = vehicle.ground_report(x)[2]
    vehicle.set_rate_commands((2.0, 2.0))
    x = _settle(vehicle, x, 12.0)
    assert x[0] > 1.0  # on the patch, whole
    assert on_sand < 1e-3 and vehicle.ground_report(x)[2] > 0.01
    sim = Simulator(VehicleModel(LAND), [-0.7, -0.6, 0.0665, 0.0, 0.0, 0.0], 0, STEP, 0.5, None, realism)
    sim.advance(500_000_000)
    assert sim.medium() == Medium.ICE


def test_a_height_map_of_a_plane_is_that_plane() -> None:
    """Heights sampled from a slope give the slope's contact: the same derivative, to rounding."""
    plane = GroundPlane(0.02, (0.1, -0.05))
    heights = tuple(tuple(plane.height(-2.0 + 0.5 * i, -2.0 + 0.5 * j) for i in range(9)) for j in range(9))
    on_map = CompiledVehicle(VehicleModel(LAND), _on_a_heightmap(HeightMap((-2.0, -2.0), 0.5, heights), "snow"))
    on_plane, _ = _vehicle(MATERIALS["snow"], plane.slope, z0=plane.z0)
    rng = np.random.default_rng(9)
    for _ in range(10):
        eta = np.array([*rng.uniform(-1.0, 1.0, 2), 0.0, *rng.normal(0.0, 0.05, 3)])
        eta[2] = plane.height(eta[0], eta[1]) + rng.uniform(0.03, 0.07)
        x = on_map.initial_state(eta, rng.normal(0.0, 0.1, 6))
        x[15:17] = rng.normal(0.0, 2.0, 2)
        u = np.array([1.0, -1.0, 0.0, 0.0])
        np.testing.assert_allclose(
            on_map.derivative(x, u, np.zeros(3)), on_plane.derivative(x, u, np.zeros(3)), rtol=1e-9, atol=1e-9
        )


@pytest.mark.parametrize("name", ["sandy_loam", "dry_sand", "clay", "snow", "ice"])
def test_the_compiled_contact_is_its_reference(name: str) -> None:
    """The kernel's derivative (the ground's wrench and the shear states' rates) is the slow
    reference's to rounding, on a slope, in and out of contact, spinning and moving."""
    vehicle, realism = _vehicle(MATERIALS[name], (0.1, -0.05))
    rng, slow = np.random.default_rng(7), _reference(realism)
    for _ in range(20):
        eta = np.array([0.1, -0.2, rng.uniform(0.03, 0.08), *rng.normal(0.0, 0.05, 2), rng.normal(0.0, 1.0)])
        _holds_to_its_reference(vehicle, slow, rng, eta)


def test_the_compiled_tow_is_its_reference() -> None:
    """A towed load's pull (tow_force) in the kernel is the reference's, at every heading and speed."""
    ground = GroundSettings(GroundPlane(0.0, (0.1, -0.05)), MATERIALS["snow"], tow_force=40.0)
    realism = RealismSettings(water_ballast=True, surface=DRY, screws=SCREWS, ground=ground)
    vehicle, rng, slow = CompiledVehicle(VehicleModel(LAND), realism), np.random.default_rng(9), _reference(realism)
    for _ in range(20):
        eta = np.array([0.1, -0.2, rng.uniform(0.03, 0.08), *rng.normal(0.0, 0.3, 2), rng.uniform(-3.0, 3.0)])
        _holds_to_its_reference(vehicle, slow, rng, eta)


def test_a_motor_at_its_torque_limit_slows_its_screw_as_the_reference_does() -> None:
    """With screw_torque_max far below what sandy loam asks of the motors (0.05 N m; the drums'
    load is about 0.5 N m as they start there), screws commanded to 3 rev/s stall: each step of
    the kernel is the reference's (water_ballast.ReferenceVehicle.step, its loads from the slow
    contact) to rounding, and the motor's torque over a step never exceeds the limit."""
    limit = 0.05
    screws = ScrewSettings(torque_max=limit)
    ground = GroundSettings(GroundPlane(), MATERIALS["sandy_loam"])
    realism = RealismSettings(water_ballast=True, surface=DRY, screws=screws, ground=ground)
    model = VehicleModel(LAND)
    vehicle = CompiledVehicle(model, realism)
    plant = WaterBallastModel(model, realism.pumps, True, realism.surface, screws, None, None, ground)
    reference = ReferenceVehicle(plant)
    assert plant.screws is not None
    x = _on_the_ground(vehicle)
    vehicle.set_rate_commands((3.0, 3.0))
    u = np.zeros(4)
    for _ in range(30):  # 0.15 s (the unlimited lag reaches 1.9 rev/s, the ground's load 0.5 N m)
        expected = reference.step(x.tolist(), u.tolist(), STEP, (0.0, 0.0, 0.0), rate_commands=(3.0, 3.0))
        loads = reference.motor_loads(x.tolist(), (0.0, 0.0, 0.0))
        y = vehicle.step(x, u, STEP, np.zeros(3))
        np.testing.assert_allclose(y, expected, rtol=1e-10, atol=1e-12)
        for i in range(2):
            torque = loads[i] + plant.screws.spin_inertia * (y[15 + i] - x[15 + i]) / STEP
            assert abs(torque) <= limit * (1.0 + 1e-9)
        x = y
    assert abs(x[15]) < 0.1 and abs(x[16]) < 0.1, x[15:17]  # stalled


def test_slip_grows_with_a_towed_load_as_wongs_traction_law_says() -> None:
    """On level cohesionless soil, towing a sled whose friction is F (tow_force): in the steady
    state the traction across the blades balances F, the blades' sliding friction and the ruts'
    compaction resistance (as on a slope, with F for W sin(alpha)), and the slip grows with F."""
    soil = Material("cohesionless", 1.0, 0.0, 5.0e6, 0.0, math.radians(35.0), 0.02, 0.1)
    rate, slips = 2.0, []
    for tow in (0.0, 5.0, 10.0):
        ground = GroundSettings(GroundPlane(), soil, tow_force=tow)
        realism = RealismSettings(water_ballast=True, surface=DRY, screws=SCREWS, ground=ground)
        vehicle = CompiledVehicle(VehicleModel(LAND), realism)
        x = _on_the_ground(vehicle)
        vehicle.set_rate_commands((rate, rate))
        x = _settle(vehicle, x, 6.0)
        report, weight, speed = vehicle.ground_report(x), _weight(), x[7]
        slips.append(1.0 - speed / (rate * SCREWS.lead))
        j = ACROSS * (rate * SCREWS.lead - speed) * LAND.l_hd / speed
        traction = ACROSS * weight * math.tan(soil.friction_angle) * mobilised(j / soil.shear_modulus)
        ruts = 0.0
        for sinkage in (report[2], report[7]):
            chord = 2.0 * math.sqrt(2.0 * RADIUS * sinkage - sinkage**2)
            ruts += chord * soil.modulus(LAND.l_hd) * sinkage ** (soil.n + 1.0) / (soil.n + 1.0)
        pull = tow + ALONG * soil.sliding_friction * weight + ruts
        assert traction == pytest.approx(pull, rel=0.01)
    assert slips[0] < slips[1] < slips[2]


def test_a_towed_load_only_takes_work_out() -> None:
    """The pull's power on the vehicle, -F s u_h, is never positive: forward, backward, sideways."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.normal(size=4)
        rotation = np.array(rotation_from_quaternion((q / np.linalg.norm(q)).tolist()))
        velocity = rng.normal(0.0, 0.5, 3)
        assert float(tow_pull(rotation, velocity, 30.0, 0.01) @ velocity) <= 1e-12


@pytest.mark.parametrize("n", sorted({m.n for m in MATERIALS.values()} | {0.5, 1.6}))
def test_the_arcs_table_is_its_integral_within_2e_4(n: float) -> None:
    """The sunk arc's integral interpolated from its table (what every step uses) against the
    quadrature, from a touch to a drum buried two diameters deep (the table's end; beyond it,
    extrapolated, within 3 % at 2.5 diameters)."""
    table = arc_table(n)
    for sinkage in [*np.geomspace(1e-6, 0.1, 30), *np.linspace(0.1, 4.0, 200)]:
        assert arc_integral(sinkage, n, table) == pytest.approx(arc_integral_exact(sinkage, n), rel=2e-4)
    assert arc_integral(5.0, n, table) == pytest.approx(arc_integral_exact(5.0, n), rel=0.03)
    j = math.sqrt(math.pi) * math.gamma(n + 1.0) / (2.0 * math.gamma(n + 1.5))  # the small-sinkage limit
    assert arc_integral_exact(1e-8, n) / 1e-8 ** (n + 0.5) == pytest.approx(2.0 * math.sqrt(2.0) * j, rel=1e-6)


def _bekker_sinkage(material: Material, load: float, params: VehicleParams = LAND) -> float:
    """Bekker's closed form for a rigid cylinder, each half of the sunk arc carrying half the load
    (a drum at rest bears on both sides of its lowest line; Bekker's towed wheel on its front
    half): z0 = [3 (W / 2) / ((3 - n) (k_c + b k_phi) sqrt(D))]^(2 / (2n + 1)), b = l_hd."""
    n, width, diameter = material.n, params.l_hd, 2.0 * (params.r_hd + params.blade_height)
    return (1.5 * load / ((3.0 - n) * (material.k_c + width * material.k_phi) * math.sqrt(diameter))) ** (
        2.0 / (2.0 * n + 1.0)
    )


def _small_sinkage(material: Material, load: float, params: VehicleParams = LAND) -> float:
    """The same half arcs without Bekker's series for the integral: W / 2 = (k_c + b k_phi)
    sqrt(D) z0^(n + 1/2) J(n), J(n) = int_0^1 (1 - t^2)^n dt = sqrt(pi) Gamma(n + 1) / (2 Gamma(n + 3/2))."""
    n, width, diameter = material.n, params.l_hd, 2.0 * (params.r_hd + params.blade_height)
    j = math.sqrt(math.pi) * math.gamma(n + 1.0) / (2.0 * math.gamma(n + 1.5))
    return (0.5 * load / ((material.k_c + width * material.k_phi) * math.sqrt(diameter) * j)) ** (1.0 / (n + 0.5))


@pytest.mark.parametrize("name, bekker", [("sandy_loam", True), ("dry_sand", True), ("clay", False)])
def test_at_rest_each_drive_carries_half_the_weight_and_sinks_as_bekker_says(name: str, bekker: bool) -> None:
    """Within 5 % of Bekker's closed form where its series holds to that (n >= 0.7; at clay's
    n = 0.5 the series alone is 6 % off), within 1 % of the exact integral of the small-sinkage
    arc everywhere (what is left is the parabola's geometry, of order z0 / R)."""
    vehicle, _ = _vehicle(MATERIALS[name])
    report = vehicle.ground_report(_on_the_ground(vehicle))
    weight = _weight()
    assert report[10] == 0.0, "the belly is clear"
    for drive in (0, 5):
        assert report[drive + 1] == pytest.approx(weight / 2.0, rel=1e-6)
        assert report[drive + 2] == pytest.approx(_small_sinkage(MATERIALS[name], weight / 2.0), rel=0.01)
        if bekker:
            assert report[drive + 2] == pytest.approx(_bekker_sinkage(MATERIALS[name], weight / 2.0), rel=0.05)
    if name == "sandy_loam":
        assert report[2] == pytest.approx(0.65e-3, abs=0.05e-3)  # the drums barely sink


def test_on_snow_the_drums_sink_past_their_radius_and_the_belly_bears() -> None:
    """Bekker's closed form for a drive carrying half the weight exceeds the drum's radius: the
    console's belly comes down onto the snow and takes part of the load."""
    snow = MATERIALS["snow"]
    assert _bekker_sinkage(snow, _weight() / 2.0) > RADIUS
    vehicle, _ = _vehicle(snow)
    x = _on_the_ground(vehicle)
    report = vehicle.ground_report(x)
    assert report[10] > 0.1 * _weight()
    assert report[1] + report[6] + report[10] == pytest.approx(_weight(), rel=1e-4)
    assert np.all(np.isfinite(x)) and abs(x[9]) < 1e-4


def _driven(material: Material, rates: tuple[float, float], seconds: float = 4.0) -> tuple[np.ndarray, np.ndarray]:
    vehicle, _ = _vehicle(material)
    x = _on_the_ground(vehicle)
    vehicle.set_rate_commands(rates)
    x = _settle(vehicle, x, seconds)
    return x, vehicle.ground_report(x)


def test_counter_rotating_drives_move_it_straight_ahead_at_the_rate_times_the_lead() -> None:
    rate = 2.0  # [rev/s]; the drums spin opposite ways (opposite hands), as in the water
    x, report = _driven(STRONG, (rate, rate))
    assert x[7] == pytest.approx(rate * SCREWS.lead, rel=0.01)
    assert abs(x[8]) < 1e-3 * rate * SCREWS.lead and abs(x[12]) < 1e-6
    assert abs(report[3]) < 0.01 and abs(report[8]) < 0.01


def test_co_rotating_drives_roll_it_sideways_at_the_spin_times_the_radius() -> None:
    rate = 2.0
    x, _ = _driven(STRONG, (rate, -rate))  # both drums spin the same way
    rolling = 2.0 * math.pi * rate * RADIUS
    assert abs(x[8]) == pytest.approx(rolling, rel=0.01)
    assert abs(x[7]) < 0.01 * rolling, "no forward motion"


def test_a_rate_difference_turns_it() -> None:
    """The right drive faster: it turns left, slower than the blades' kinematics say (the drums
    scrub sideways along their length as they turn)."""
    x, _ = _driven(STRONG, (1.0, 2.0), seconds=2.0)
    kinematic = (2.0 - 1.0) * SCREWS.lead / (2.0 * LAND.d_hd)  # [rad/s]
    assert 0.1 * kinematic < x[12] < kinematic


def test_on_a_frictionless_ground_the_drives_spin_and_the_centre_of_mass_stays() -> None:
    """No cohesion, no friction angle, no sliding friction: the ground pushes only along its
    normal (up), so nothing moves the centre of mass sideways, however the drums spin."""
    frictionless = dataclasses.replace(MATERIALS["sandy_loam"], cohesion=0.0, friction_angle=0.0, sliding_friction=0.0)
    vehicle, _ = _vehicle(frictionless)
    x0 = _on_the_ground(vehicle)
    vehicle.set_rate_commands((3.0, -1.0))
    x = _settle(vehicle, x0, 3.0)
    assert abs(x[15]) > 2.9 and abs(x[16]) > 0.9, "the drums spin"
    np.testing.assert_allclose(x[0:2], x0[0:2], rtol=0.0, atol=1e-12)


def _slope_limit(material: Material) -> float:
    """The steepest slope [rad] a stopped, cohesionless vehicle facing up it holds: the weight's
    pull down the slope, split across the blade and along it, within N tan(phi) and mu_t N."""
    return math.atan(min(math.tan(material.friction_angle) / ACROSS, material.sliding_friction / ALONG))


@pytest.mark.parametrize("fraction, holds", [(0.8, True), (1.2, False)])
def test_a_stopped_vehicle_holds_on_a_slope_below_the_limit_and_slides_above(fraction: float, holds: bool) -> None:
    loose = Material("cohesionless", 1.0, 0.0, 5.0e6, 0.0, math.radians(30.0), 0.01, 0.3)
    angle = fraction * _slope_limit(loose)
    vehicle, _ = _vehicle(loose, (math.tan(angle), 0.0))
    x = _on_the_ground(vehicle, (math.tan(angle), 0.0))  # the screws stand still (rate 0)
    x_later = _settle(vehicle, x, 4.0)
    moved = np.linalg.norm(x_later[0:3] - x[0:3])
    if holds:
        assert moved < 1e-3 and np.linalg.norm(x_later[7:10]) < 1e-4
    else:
        assert moved > 0.1


def test_slip_grows_with_the_pull_as_wongs_traction_law_says() -> None:
    """Driving up slopes of growing grade (a growing pull, W sin(alpha) on the vehicle): in the
    steady state the drives' traction across the blades, S Phi(j / K) with j the shear
    displacement at the patch's end (the across-blade slip speed times the time a soil element
    spends under the drum, l_hd / u), balances the pull, the blades' sliding friction and the
    ruts' compaction resistance (the chord times k z^(n+1) / (n+1), z the drums' sinkage)."""
    soil = Material("cohesionless", 1.0, 0.0, 5.0e6, 0.0, math.radians(35.0), 0.02, 0.1)
    rate, slips = 2.0, []
    for grade in (0.05, 0.15, 0.25):
        vehicle, _ = _vehicle(soil, (grade, 0.0))
        x = _on_the_ground(vehicle, (grade, 0.0))
        vehicle.set_rate_commands((rate, rate))
        x = _settle(vehicle, x, 6.0)
        report = vehicle.ground_report(x)
        alpha, weight = math.atan(grade), _weight()
        speed = x[7]
        slips.append(1.0 - speed / (rate * SCREWS.lead))
        j = ACROSS * (rate * SCREWS.lead - speed) * LAND.l_hd / speed  # |v_b| l_hd / u
        strength = weight * math.cos(alpha) * math.tan(soil.friction_angle)
        traction = ACROSS * strength * mobilised(j / soil.shear_modulus)
        ruts = 0.0
        for sinkage in (report[2], report[7]):
            chord = 2.0 * math.sqrt(2.0 * RADIUS * sinkage - sinkage**2)
            ruts += chord * soil.modulus(LAND.l_hd) * sinkage ** (soil.n + 1.0) / (soil.n + 1.0)
        pull = weight * math.sin(alpha) + ALONG * soil.sliding_friction * weight * math.cos(alpha) + ruts
        assert traction == pytest.approx(pull, rel=0.01)
    assert slips[0] < slips[1] < slips[2]


def _energy(params: VehicleParams, x: np.ndarray) -> float:
    """Kinetic (the rigid body's, in air) plus the weight's potential [J], the drums half full."""
    plant = WaterBallastModel(VehicleModel(params), RealismSettings().pumps)
    nu = x[7:13]
    return 0.5 * float(nu @ plant.rigid_body_mass(x[13:15]) @ nu) + VehicleModel(params).coeff.m_T * params.g * x[2]


def test_the_traction_never_adds_energy_beyond_the_motors_work() -> None:
    """E(t) - E(0) <= the motors' work, the integral of -Omega_i Q_i (Q_i the ground's torque on
    drum i), while driving, turning and stopping on sandy loam."""
    vehicle, _ = _vehicle(MATERIALS["sandy_loam"])
    x = _on_the_ground(vehicle)
    e0, work = _energy(LAND, x), 0.0
    for rates in ((2.0, 2.0), (1.0, 3.0), (0.0, 0.0), (-2.0, 2.0)):
        vehicle.set_rate_commands(rates)
        for _ in range(200):
            before = vehicle.ground_report(x)
            x_next = vehicle.step(x, np.zeros(4), STEP, np.zeros(3))
            after = vehicle.ground_report(x_next)
            for i, hand in enumerate((-1.0, 1.0)):  # the trapezoid of -Omega Q over the step
                power = [-hand * 2.0 * math.pi * s[15 + i] * r[5 * i + 4] for s, r in ((x, before), (x_next, after))]
                work += 0.5 * STEP * sum(power)
            x = x_next
        assert _energy(LAND, x) - e0 <= work + 1e-3
    assert work > 1.0


def _simulator(world: GroundSettings | None, z: float, surface_z: float = -100.0) -> Simulator:
    realism = RealismSettings(
        water_ballast=True, surface=SurfaceSettings(surface_z=surface_z), screws=SCREWS, ground=world
    )
    return Simulator(VehicleModel(LAND), [0.0, 0.0, z, 0.0, 0.0, 0.0], 0, STEP, 0.5, None, realism)


def test_the_simulator_takes_rate_commands_and_reports_the_contact_and_the_medium() -> None:
    sim = _simulator(GroundSettings(material=MATERIALS["sandy_loam"]), 0.0665)
    assert not sim.command_rates([math.nan, 1.0, 0.0, 0.0]) and sim.rejected_commands == 1
    assert sim.command_rates([9.0, 2.0, 0.0, 0.0]) and sim.saturated == [True, False, False, False]
    assert sim.rate_command == (SCREWS.n_max, 2.0)
    sim.advance(200_000_000)
    assert sim.screw_rates[1] == pytest.approx(2.0 * (1.0 - math.exp(-0.2 / SCREWS.motor_time_constant)), rel=1e-9)
    contact = sim.ground_contact
    assert contact.contact == (True, True) and sum(contact.load) == pytest.approx(_weight(), rel=0.05)
    assert sim.medium() == Medium.GROUND and contact.belly_load == 0.0
    assert sim.command([0.0, 0.0, 0.0, 0.0]) and sim.rate_command is None  # a thrust command: thrust again
    sim.command_rates([2.0, 2.0, 0.0, 0.0])
    sim.advance(1_000_000_000)
    sim.advance(1_000_000_000)  # begun past cmd_timeout (0.5 s) without a command: the screws stop
    assert sim.timed_out and sim.rate_command == (0.0, 0.0)
    assert max(abs(n) for n in sim.screw_rates) < 0.01


def test_the_medium_follows_the_ground_and_the_water() -> None:
    on_ice = _simulator(GroundSettings(material=MATERIALS["ice"]), 0.0665)
    on_ice.advance(100_000_000)
    assert on_ice.medium() == Medium.ICE
    assert _simulator(None, 0.0, surface_z=5.0).medium() == Medium.WATER
    assert _simulator(None, 0.0, surface_z=0.0).medium() == Medium.SURFACE
    assert _simulator(None, 0.0).medium() == Medium.AIR  # dry, off any ground
    paper = Simulator(VehicleModel(), [0.0] * 6, 0)
    assert paper.medium() == Medium.WATER and paper.ground_contact == NO_CONTACT
    assert not paper.command_rates([1.0, 1.0, 0.0, 0.0]) and paper.rejected_commands == 0  # no screws


def test_the_batch_steps_ground_vehicles_as_the_single_vehicle_does() -> None:
    """The batch's columns (its threads, its tables) and CompiledVehicle on the same ground and
    commands, bit for bit: materials, slopes and rates varied across the columns."""
    cases = [
        ("sandy_loam", (0.0, 0.0), (2.0, 2.0)),
        ("snow", (0.1, 0.0), (1.0, 3.0)),
        ("ice", (0.0, 0.05), (2.0, -2.0)),
    ]
    singles, realisms = [], []
    for name, slope, rates in cases:
        vehicle, realism = _vehicle(MATERIALS[name], slope)
        vehicle.set_rate_commands(rates)
        singles.append(vehicle)
        realisms.append(realism)
    batch = BatchModel([VehicleModel(LAND)] * len(cases), realisms)
    for j, (_, _, rates) in enumerate(cases):
        batch.table[j, Col.RATE_MODE : Col.RATE_MODE + 2] = 1.0
        batch.table[j, Col.RATE_COMMAND : Col.RATE_COMMAND + 2] = rates
    pose = np.array([0.0, 0.0, 0.0665, 0.0, 0.0, 0.0])
    columns = batch.initial_state(np.tile(pose, (len(cases), 1)), np.zeros((len(cases), 6)))
    states = [vehicle.initial_state(pose, np.zeros(6)) for vehicle in singles]
    for _ in range(400):  # 2 s: set down, under way
        columns = batch.step(columns, np.zeros((4, len(cases))), STEP)
        states = [vehicle.step(x, np.zeros(4), STEP, np.zeros(3)) for vehicle, x in zip(singles, states, strict=True)]
    np.testing.assert_array_equal(columns, np.array(states).T)
    assert np.all(np.abs(columns[7]) + np.abs(columns[8]) > 0.05), "every one is moving"


@pytest.mark.parametrize("name", sorted(MATERIALS))
def test_at_rest_with_its_drums_empty_a_small_roll_dies_out_on_every_material(name: str) -> None:
    """The contact's damping within the 5 ms RK4 step's stability: the lightest vehicle (drums
    empty) set down with a 1e-6 rad roll comes to rest level, each drive carrying half."""
    ground = GroundSettings(GroundPlane(0.0, (0.0, 0.0)), MATERIALS[name])
    realism = RealismSettings(water_ballast=True, surface=DRY, screws=SCREWS, ground=ground, initial_fill=(0.0, 0.0))
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    vehicle.set_rate_commands((0.0, 0.0))
    x = _settle(vehicle, vehicle.initial_state(np.array([0.0, 0.0, 0.0665, 1e-6, 0.0, 0.0]), np.zeros(6)), 5.0)
    report = vehicle.ground_report(x)
    assert report[1] == pytest.approx(report[6], rel=1e-6)
    assert np.linalg.norm(x[10:13]) < 1e-9


def _under_the_sheet(
    rates: tuple[float, float], seconds: float, leads: tuple[Lead, ...] = ()
) -> tuple[np.ndarray, np.ndarray]:
    """The land vehicle under a sheet of ice 0.5 m thick, its drums empty and upside down (roll pi:
    the drums, under the console on land, are then its highest points), set just below the
    underside and settled for 3 s, then driven at `rates` for `seconds`. Returns the state and the
    ground's report of the settled state."""
    sheet = IceSheet(0.5, SURFACE_Z, LAND.rho, leads)
    vehicle = CompiledVehicle(VehicleModel(LAND), _on_a_sheet(sheet, empty=True))
    vehicle.set_rate_commands((0.0, 0.0))
    x = vehicle.initial_state(np.array([0.0, 0.0, sheet.underside - TIPS - 0.005, math.pi, 0.0, 0.0]), np.zeros(6))
    x = _settle(vehicle, x, 3.0)
    report = vehicle.ground_report(x)
    vehicle.set_rate_commands(rates)
    return _settle(vehicle, x, seconds), report


def test_upside_down_under_ice_the_empty_drums_bear_on_its_underside_and_the_screws_drive() -> None:
    """At rest the buoyant vehicle is held by its drums against the ice, the console clear;
    counter-rotation drives it along body x at about the rate times the lead, as on the ground
    (the contact is on the same side of the body). (Co-rotation, which rolls it sideways on the
    ground, here also yaws it: the light load under ice is still to be looked into.)"""
    x, report = _under_the_sheet((0.0, 0.0), 0.0)
    assert report[0] == report[5] == 1.0 and report[10] == 0.0  # the drums touch, the console does not
    assert report[1] == pytest.approx(report[6], rel=1e-6) and report[1] > 1.0  # [N] each
    assert np.all(np.abs(x[7:13]) < 1e-4) and abs(x[4]) == pytest.approx(1.0, abs=1e-6)  # at rest, upside down
    ahead, _ = _under_the_sheet((2.0, 2.0), 4.0)
    assert ahead[7] == pytest.approx(2.0 * SCREWS.lead, rel=0.05) and abs(ahead[8]) < 0.01 * ahead[7]


def test_under_a_lead_nothing_holds_it_down_and_it_rises_through_the_open_water() -> None:
    """The same vehicle under a lead (a circle of open water 1 m across above it) touches no face:
    buoyant, it rises past the underside into the lead."""
    x, report = _under_the_sheet((0.0, 0.0), 2.0, (Lead((0.0, 0.0), 0.5),))
    assert not report[0] and not report[5] and report[10] == 0.0
    assert x[2] > IceSheet(0.5, SURFACE_Z, LAND.rho).underside


def test_on_the_sheet_it_rests_on_the_top_face_and_drives_as_on_ice() -> None:
    """Set down on the sheet's top (a freeboard above the water), the drums bear the whole weight
    and the simulator says ICE; a drive over a lead loses its support."""
    sheet = IceSheet(0.5, SURFACE_Z, LAND.rho, (Lead((0.0, -1.5), 0.9),))  # its edge at y = -0.6
    realism = _on_a_sheet(sheet)
    vehicle = CompiledVehicle(VehicleModel(LAND), realism)
    vehicle.set_rate_commands((0.0, 0.0))
    x = _settle(
        vehicle, vehicle.initial_state(np.array([0.0, 0.0, sheet.top + 0.0665, 0.0, 0.0, 0.0]), np.zeros(6)), 3.0
    )
    report = vehicle.ground_report(x)
    assert report[0] == report[5] == 1.0 and report[1] + report[6] == pytest.approx(_weight(), rel=0.02)
    assert x[2] > sheet.top
    over = x.copy()
    over[1] = -0.6 + 0.5 * LAND.d_hd  # its right drive (body -y) over the lead, the left not
    edge = vehicle.ground_report(over)
    assert edge[0] == 1.0 and edge[5] == 0.0
    sim = Simulator(VehicleModel(LAND), [*x[:3].tolist(), 0.0, 0.0, 0.0], 0, STEP, 0.5, None, realism)
    sim.advance(100_000_000)
    assert sim.medium() == Medium.ICE


def test_against_the_underside_the_simulator_says_under_ice() -> None:
    sheet = IceSheet(0.5, SURFACE_Z, LAND.rho)
    pose = [0.0, 0.0, sheet.underside - TIPS - 0.005, math.pi, 0.0, 0.0]
    sim = Simulator(VehicleModel(LAND), pose, 0, STEP, 0.5, None, _on_a_sheet(sheet, empty=True))
    assert sim.medium() == Medium.WATER
    sim.advance(3_000_000_000)  # buoyant, it rises against the ice and settles there
    assert sim.ground_contact.contact == (True, True) and sim.medium() == Medium.UNDER_ICE


@pytest.mark.parametrize("material", ["snow", "ice"])
def test_from_a_lead_it_climbs_a_snowy_edge_onto_the_sheet_and_stalls_on_a_bare_ice_one(material: str) -> None:
    """Afloat in a lead 3 m in radius (its drums empty), driven at the sheet's edge (0.3 m of ice,
    a cone 1 m wide: 17 degrees): on snow its blades climb the edge onto the top and drive on; on
    bare ice, whose blades bite with 0.15 (less than tan 17 degrees = 0.3), it stops on the edge."""
    sheet = IceSheet(0.3, SURFACE_Z, LAND.rho, (Lead((0.0, 0.0), 3.0),), edge_width=1.0)
    vehicle = CompiledVehicle(VehicleModel(LAND), _on_a_sheet(sheet, material, empty=True))
    vehicle.set_rate_commands((0.0, 0.0))
    x = _settle(vehicle, vehicle.initial_state(np.array([1.5, 0.0, SURFACE_Z, 0.0, 0.0, 0.0]), np.zeros(6)), 2.0)
    assert vehicle.ground_report(x)[[0, 5]].tolist() == [0.0, 0.0]  # afloat, off the ice
    vehicle.set_rate_commands((2.0, 2.0))
    x = _settle(vehicle, x, 12.0)
    report = vehicle.ground_report(x)
    assert report[0] == report[5] == 1.0
    if material == "snow":  # on the top beyond the rim, driving on
        assert x[0] > 3.4 and x[2] > sheet.top and x[7] > 0.15
    else:  # held on the cone, short of the rim
        assert 2.0 < x[0] < 2.9 and x[2] < sheet.top and abs(x[7]) < 0.01


def test_on_a_snow_covered_sheet_the_drums_sink_into_the_snow_on_top_and_bear_on_the_bare_ice_below() -> None:
    """The top of snow, the underside of ice: set down on the top, the drums sink into the snow as
    on a snowfield (centimetres); against the underside, upside down, they press the rigid ice
    (a millimetre and a half at most)."""
    sheet = IceSheet(0.5, SURFACE_Z, LAND.rho)
    vehicle = CompiledVehicle(VehicleModel(LAND), _on_a_sheet(sheet, "snow", underside="ice"))
    vehicle.set_rate_commands((0.0, 0.0))
    on_top = _settle(
        vehicle, vehicle.initial_state(np.array([0.0, 0.0, sheet.top + 0.0665, 0.0, 0.0, 0.0]), np.zeros(6)), 3.0
    )
    assert vehicle.ground_report(on_top)[2] > 0.01
    empty = CompiledVehicle(VehicleModel(LAND), _on_a_sheet(sheet, "snow", empty=True, underside="ice"))
    empty.set_rate_commands((0.0, 0.0))
    pose = np.array([0.0, 0.0, sheet.underside - TIPS - 0.005, math.pi, 0.0, 0.0])
    below = empty.ground_report(_settle(empty, empty.initial_state(pose, np.zeros(6)), 3.0))
    assert below[0] == below[5] == 1.0 and 0.0 < below[2] < 0.0015
