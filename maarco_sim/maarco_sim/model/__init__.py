"""The MAARCO underwater model as a plain numpy library (no ROS).

from maarco_sim.model import VehicleParams, VehicleModel
model = VehicleModel(VehicleParams())
model.coefficients(); model.mass_matrix(); model.acceleration(eta, nu, u)
"""

from maarco_sim.model.actuators import ActuatorDynamics, Actuators, clip_command
from maarco_sim.model.coefficients import UNITS, Coefficients
from maarco_sim.model.derivation import derive
from maarco_sim.model.dynamics import VehicleModel, input_matrix, input_wrench
from maarco_sim.model.integrator import Integrator, NonFiniteStateError, VehicleState
from maarco_sim.model.params import PRESETS, VEHICLE_PARAMETERS, ParameterError, VehicleParams, load_ros_parameters

__all__ = [
    "PRESETS",
    "UNITS",
    "VEHICLE_PARAMETERS",
    "ActuatorDynamics",
    "Actuators",
    "Coefficients",
    "Integrator",
    "NonFiniteStateError",
    "ParameterError",
    "VehicleModel",
    "VehicleParams",
    "VehicleState",
    "clip_command",
    "derive",
    "input_matrix",
    "input_wrench",
    "load_ros_parameters",
]
