"""Derived coefficients: the worked values of docs/model.md, and a second set computed independently."""

import math

import pytest

from maarco_sim.model import ParameterError, VehicleModel, VehicleParams

WORKED = {
    "m_T": 6.4570,
    "I_xx": 0.30133,
    "I_yy": 0.047743,
    "I_zz": 0.33760,
    "X_udot": -0.93520,
    "Y_vdot": -5.1499,
    "Z_wdot": -5.1499,
    "K_pdot": -0.22640,
    "M_qdot": -0.023919,
    "N_rdot": -0.023919,
    "X_uu": -2.5765,
    "Y_vv": -46.931,
    "Z_ww": -46.931,
    "M_qq": -0.040025,
    "N_rr": -0.040025,
    "K_pp": -0.83508,
}


def test_worked_values_of_the_defaults() -> None:
    coefficients = VehicleModel(VehicleParams()).coefficients()
    for name, value in WORKED.items():
        assert coefficients[name] == pytest.approx(value, rel=5e-5), name


def _independent(
    r: float, l: float, a: float, b: float, d: float, m_cc: float, m_hd: float, rho: float
) -> dict[str, float]:
    """The same quantities by other routes: numeric integration and textbook forms."""
    from scipy.integrate import quad

    # alpha0, beta0 as integrals (Lamb): alpha0 = a b^2 int_0^inf ds / ((a^2+s)^1.5 (b^2+s))
    alpha0 = a * b * b * quad(lambda s: 1 / ((a * a + s) ** 1.5 * (b * b + s)), 0, math.inf)[0]
    beta0 = a * b * b * quad(lambda s: 1 / ((a * a + s) ** 0.5 * (b * b + s) ** 2), 0, math.inf)[0]
    m_f = rho * 4 / 3 * math.pi * a * b * b
    hd = rho * math.pi * r * r
    strip = lambda width, half: quad(lambda c: width(c) * abs(c) ** 3, -half, half)[0]  # noqa: E731
    cc_strip = strip(lambda c: 2 * b * math.sqrt(max(0.0, 1 - (c / a) ** 2)), a)
    hd_strip = strip(lambda c: 2 * r, l / 2)
    m_qdot_cc = (
        -0.2
        * (b * b - a * a) ** 2
        * (alpha0 - beta0)
        / (2 * (b * b - a * a) + (b * b + a * a) * (beta0 - alpha0))
        * m_f
    )
    return {
        "m_T": m_cc + 2 * m_hd,
        "I_xx": 0.4 * m_cc * b * b + 2 * m_hd * (r * r / 2 + d * d),
        "I_zz": m_cc * (a * a + b * b) / 5 + 2 * m_hd * ((3 * r * r + l * l) / 12 + d * d),
        "X_udot": -alpha0 / (2 - alpha0) * m_f,
        "Y_vdot": -beta0 / (2 - beta0) * m_f - 2 * hd * l,
        "K_pdot": -2 * hd * l * d * d,
        "M_qdot": m_qdot_cc - 2 * hd * l**3 / 12,
        "Y_vv": -0.5 * rho * math.pi * a * b * 1.2 - 2 * 0.5 * rho * 1.1 * 2 * r * l,
        "N_rr": -0.5 * rho * 1.2 * cc_strip - 2 * 0.5 * rho * 1.1 * hd_strip,
        "K_pp": -2 * 0.5 * rho * 1.1 * 2 * r * l * d**3,
    }


def test_second_parameter_set_matches_independent_computation() -> None:
    values = {
        "r_hd": 0.05,
        "l_hd": 0.6,
        "a_cc": 0.3,
        "b_cc": 0.12,
        "d_hd": 0.4,
        "m_cc": 9.0,
        "m_hd": 2.5,
        "rho": 1025.0,
    }
    model = VehicleModel(VehicleParams(**values))
    expected = _independent(
        values["r_hd"],
        values["l_hd"],
        values["a_cc"],
        values["b_cc"],
        values["d_hd"],
        values["m_cc"],
        values["m_hd"],
        values["rho"],
    )
    coefficients = model.coefficients()
    for name, value in expected.items():
        assert coefficients[name] == pytest.approx(value, rel=1e-6), name
    assert coefficients["ballast_max"] == pytest.approx(0.5 * 1025 * 9.81 * math.pi * 0.05**2 * 0.6)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"a_cc": 0.05}, "a_cc"),
        ({"r_hd": -1.0}, "r_hd"),
        ({"m_hd": float("nan")}, "m_hd"),
        ({"rho": "water"}, "rho"),
        ({"linear_damping": (1.0, 0, 0, 0, 0, 0)}, "linear_damping"),
        ({"z_b": float("inf")}, "z_b"),
    ],
)
def test_bad_parameters_are_clear_errors(changes: dict[str, object], message: str) -> None:
    with pytest.raises(ParameterError, match=message):
        VehicleParams().replace(**changes)


def test_presets_and_yaml(tmp_path) -> None:  # type: ignore[no-untyped-def]
    assert VehicleParams.preset("paper").z_b == 0.0
    with pytest.raises(ParameterError, match="unknown preset"):
        VehicleParams.preset("nope")
    path = tmp_path / "p.yaml"
    path.write_text(
        "/**:\n  ros__parameters:\n    preset: paper\n    rho: 1025.0\n"
        "sim_node:\n  ros__parameters:\n    rho: 1020.0\n    time_mode: lockstep\n"
    )
    params = VehicleParams.from_yaml(path, "/maarco/sim_node")
    assert (params.z_b, params.rho) == (0.0, 1020.0)
    path.write_text("sim_node: [1, 2")
    with pytest.raises(ParameterError, match="not valid YAML"):
        VehicleParams.from_yaml(path)
    with pytest.raises(ParameterError, match="cannot read"):
        VehicleParams.from_yaml(tmp_path / "missing.yaml")


def test_print_shows_the_table() -> None:
    text = str(VehicleModel())
    assert "X_udot" in text and "kg m^2" in text
