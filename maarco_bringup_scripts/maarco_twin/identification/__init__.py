"""System identification (ROS-free): the model's coefficients from recorded runs (docs/identification.md).

    recording = Recording.from_states("run", odom_t, eta, nu, input_t, inputs)
    result = identify([recording], ["X_uu", "N_rr", "z_b"], VehicleParams())
    result.params          # the base parameters with the estimates (coefficient overrides, z_b, gains)

Two stages, as in the field's practice (Klein and Morelli 2006, ch. 5 and 6):

1. Equation error: the states are smoothed and differentiated with a Savitzky-Golay filter, and the
   equation of motion M nu_dot + C(nu) nu + D(nu) nu + g(eta) = B(eta) G u, which is affine in
   every fitted coefficient, is solved for them by linear least squares: the first estimate.
2. Output error: the model is simulated open loop over windows of the recording, each from the
   recorded state at its start, and the coefficients are refined to minimise the difference between
   the simulated and the measured channels, with scipy.optimize.least_squares under the physical
   bounds (added mass and damping <= 0, masses > 0, z_b >= 0, gains > 0). All windows and the
   Jacobian's perturbations are simulated in one batch (maarco_sim.model.batch).

The measured channels may be ground-truth odometry or the vehicle's sensors (IMU orientation and
rates, depth, DVL velocity, at their own stamps); a gyro's constant bias is then fitted as well.
The estimates come with standard errors, their correlation, the condition number of the scaled
Jacobian and the residuals; a coefficient that the data does not excite is named in a warning.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.optimize import least_squares

from maarco_sim.model import VehicleParams
from maarco_twin.identification.equation_error import equation_error, smoothed
from maarco_twin.identification.output_error import OutputErrorProblem
from maarco_twin.identification.recording import (
    CHANNELS,
    FITTABLE,
    IdentificationError,
    Recording,
    Settings,
    bounds,
    check_names,
    parameter_values,
    with_values,
)
from maarco_twin.identification.report import Identification, report

__all__ = [
    "CHANNELS",
    "FITTABLE",
    "Identification",
    "IdentificationError",
    "Recording",
    "Settings",
    "check_names",
    "identify",
    "parameter_values",
    "with_values",
]


DEFAULT_SETTINGS = Settings()


def identify(
    recordings: Sequence[Recording], names: Sequence[str], base: VehicleParams, settings: Settings = DEFAULT_SETTINGS
) -> Identification:
    """Estimate the quantities `names` (of FITTABLE) from the recordings, starting from `base`:
    the equation error's estimate refined by the output error (`OutputErrorProblem`)."""
    check_names(names)
    names = tuple(names)
    if not recordings:
        raise IdentificationError("no recordings to identify from")
    initial = parameter_values(base, names)
    reference = np.array(
        [v if v != 0.0 else (0.01 if n == "z_b" else 1.0) for n, v in zip(names, initial, strict=True)]
    )
    states = [smoothed(r, settings) for r in recordings]
    problem = OutputErrorProblem(recordings, states, names, base, reference, settings)
    first = equation_error(states, names, base, reference)
    lower, upper = np.array([bounds(n, r) for n, r in zip(names, reference, strict=True)]).T
    before = problem.residuals(problem.start(np.ones(len(names))))
    z = problem.start(first)
    if not settings.equation_error_only:
        fit = least_squares(
            problem.residuals,
            z,
            jac=problem.jacobian,
            bounds=problem.bounds(lower, upper),
            x_scale=1.0,
            ftol=1e-12,
            xtol=1e-12,
            gtol=1e-12,
            max_nfev=settings.max_evaluations,
        )
        z = fit.x
    return report(problem, z, first, initial, before, lower)
