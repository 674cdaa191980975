"""Calibrated coefficients: `coefficients.<name>` overrides and the drives' gains, in the model,
the realistic plant, the allocation and the params file; no ROS."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from maarco_control.allocation import allocate
from maarco_ros.parameter_table import dump_params_file
from maarco_sim.model import ParameterError, VehicleModel, VehicleParams
from maarco_sim.model.coefficients import OVERRIDABLE
from maarco_sim.model.derivation import body_hydrodynamics
from maarco_sim.model.water_ballast import PumpSettings, WaterBallastModel
from maarco_sim.parameters import SIM_NODE_PARAMETERS

CALIBRATED = {"X_uu": -3.1, "Z_ww": -40.0, "N_rr": -0.05, "K_pdot": -0.3, "Z_wdot": -6.0, "I_xx": 0.33}


def test_an_override_replaces_exactly_that_coefficient_and_nothing_else() -> None:
    default = VehicleModel().coefficients()
    calibrated = VehicleModel(VehicleParams(coefficients=CALIBRATED)).coefficients()
    for name, value in default.items():
        assert calibrated[name] == CALIBRATED.get(name, value)


def test_without_overrides_the_coefficients_are_the_derived_ones_bit_for_bit() -> None:
    assert VehicleModel(VehicleParams(coefficients={})).coefficients() == VehicleModel().coefficients()


def test_the_weight_follows_an_overridden_mass_unless_it_is_given() -> None:
    c = VehicleModel(VehicleParams(coefficients={"m_T": 7.0})).coeff
    assert c.weight == pytest.approx(7.0 * 9.81)
    assert VehicleModel(VehicleParams(coefficients={"m_T": 7.0, "weight": 60.0})).coeff.weight == 60.0


def test_each_bodys_share_scales_to_the_overridden_total() -> None:
    console, drive = body_hydrodynamics(VehicleParams(coefficients=CALIBRATED))
    totals = dict(
        zip(
            ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot"),
            np.add(console.added_mass, 2 * np.array(drive.added_mass)),
            strict=True,
        )
    )
    totals |= dict(
        zip(
            ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr"),
            np.add(console.quadratic_drag, 2 * np.array(drive.quadratic_drag)),
            strict=True,
        )
    )
    for name, value in CALIBRATED.items():
        if name in totals:
            assert totals[name] == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize(
    ("coefficients", "message"),
    [
        ({"X_u": -1.0}, "unknown coefficient 'X_u' (did you mean X_uu?)"),
        ({"thrust_max": 5.0}, "unknown coefficient 'thrust_max'"),
        ({"X_uu": 1.0}, "coefficients.X_uu: 1.0 is invalid; it must be <= 0"),
        ({"m_T": 0.0}, "coefficients.m_T: 0.0 is invalid; it must be > 0"),
        ({"N_rr": "fast"}, "coefficients.N_rr: expected a number"),
        ({"N_rr": math.nan}, "coefficients.N_rr: nan is invalid; it must be finite"),
    ],
)
def test_a_bad_override_names_the_coefficient(coefficients: dict, message: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(ParameterError, match=re.escape(message)):
        VehicleParams(coefficients=coefficients)


def test_every_overridable_coefficient_is_a_declared_parameter() -> None:
    for name in OVERRIDABLE.names:
        spec = SIM_NODE_PARAMETERS[f"coefficients.{name}"]
        assert spec.default is None and spec.optional


@pytest.mark.parametrize("nested", [True, False])
def test_a_params_file_sets_them_nested_or_flat_and_as_mapping_writes_them_back(tmp_path: Path, nested: bool) -> None:
    values: dict = {"thrust_gain": [0.9, 1.05], "z_b": 0.015}  # type: ignore[type-arg]
    if nested:
        values["coefficients"] = CALIBRATED
    else:
        values |= {f"coefficients.{k}": v for k, v in CALIBRATED.items()}
    path = tmp_path / "calibrated.yaml"
    path.write_text(dump_params_file({"/**": {"ros__parameters": values}}))
    params = VehicleParams.from_yaml(path, "sim_node")
    assert dict(params.coefficients) == CALIBRATED and params.thrust_gain == (0.9, 1.05) and params.z_b == 0.015
    assert VehicleParams.from_mapping(params.as_mapping()) == params


def test_the_gains_scale_each_drives_force_in_the_model() -> None:
    gains = VehicleParams(thrust_gain=(0.8, 1.2), ballast_gain=(1.1, 0.7))
    calibrated, ideal = VehicleModel(gains), VehicleModel()
    eta, nu, u = np.array([0, 0, 0, 0.2, -0.1, 0.3]), np.array([0.1, 0, 0.05, 0.1, 0, -0.1]), [2.0, -1.0, 1.5, 0.5]
    np.testing.assert_allclose(
        calibrated.acceleration(eta, nu, u), ideal.acceleration(eta, nu, [1.6, -1.2, 1.65, 0.35]), rtol=1e-14
    )
    np.testing.assert_allclose(calibrated.input_matrix(eta) @ u, ideal.input_matrix(eta) @ [1.6, -1.2, 1.65, 0.35])


def test_the_allocation_divides_by_the_gains_and_realises_the_wrench() -> None:
    model = VehicleModel(VehicleParams(thrust_gain=(0.8, 1.2), ballast_gain=(1.1, 0.7)))
    tau = np.array([1.0, 0.0, 0.5, 0.1, 0.0, 0.2])
    allocation = allocate(tau, 0.1, -0.05, model.params.d_hd, 10.0, 4.9, model.gains)
    eta = np.array([0, 0, 0, 0.1, -0.05, 0])
    np.testing.assert_allclose((model.input_matrix(eta) @ allocation.u)[[0, 2, 3, 5]], tau[[0, 2, 3, 5]], atol=1e-12)
    np.testing.assert_allclose(allocation.realised, model.input_matrix(eta) @ allocation.u, atol=1e-12)


def test_the_realistic_plant_at_half_fill_is_the_calibrated_model() -> None:
    model = VehicleModel(VehicleParams(coefficients=CALIBRATED))
    plant = WaterBallastModel(model, PumpSettings())
    half = np.array([0.5, 0.5]) * plant.v_cyl
    np.testing.assert_allclose(plant.mass_matrix(half), model.mass_matrix(), rtol=1e-12)
    rng = np.random.default_rng(2)
    for _ in range(10):
        eta = np.concatenate([np.zeros(3), rng.uniform(-0.5, 0.5, size=3)])
        nu = rng.normal(scale=0.3, size=6)
        up = np.array([-math.sin(eta[4]), math.cos(eta[4]) * math.sin(eta[3]), math.cos(eta[4]) * math.cos(eta[3])])
        thrusts = rng.normal(size=2)
        expected = model.acceleration(eta, nu, np.array([*thrusts, 0.0, 0.0]))
        got = plant.acceleration(up, nu, half, np.zeros(2), thrusts, np.zeros(3))
        np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)
