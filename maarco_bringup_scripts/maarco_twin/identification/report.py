"""What an identification reports: the estimates, their standard errors and correlation, the
condition of the problem, the residuals before and after, and warnings for what the data does not
determine."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from maarco_sim.model import VehicleParams
from maarco_sim.model.kinematics import Array
from maarco_twin.identification.output_error import OutputErrorProblem, Windows
from maarco_twin.identification.recording import RATES, with_values

UNEXCITED_RELATIVE_ERROR = 0.25  # a relative standard error above this: not excited [-]


@dataclasses.dataclass(frozen=True)
class Identification:
    """The estimates and how well the data determines them."""

    names: tuple[str, ...]
    initial: dict[str, float]  # the base parameters' values
    equation_error: dict[str, float]  # the first estimate
    estimates: dict[str, float]  # the output-error refinement [SI units]
    std_errors: dict[str, float]  # one standard error of each estimate, same units
    correlation: Array  # P x P
    condition_number: float  # of the Jacobian with each coefficient relative to its starting value
    residual_rms: dict[str, tuple[float, float]]  # channel -> (with the base parameters, with the estimates)
    warnings: list[str]
    params: VehicleParams  # the base parameters with the estimates
    nuisance: dict[str, float]  # e.g. the gyro's bias [rad/s]
    evaluations: int

    def relative_std_errors(self) -> dict[str, float]:
        return {n: abs(self.std_errors[n] / self.estimates[n]) if self.estimates[n] else math.inf for n in self.names}


def residual_rms(windows: Windows, before: Array, after: Array) -> dict[str, tuple[float, float]]:
    """Per channel, the RMS of simulated - measured with the base parameters and with the estimates."""
    rms = {}
    offset = 0
    for channel, (window, *_) in windows.measured.items():
        rows = slice(offset, offset + len(window))
        scale = windows.scale[channel]
        rms[channel] = (
            float(np.sqrt(np.mean(before[rows] ** 2)) * scale),
            float(np.sqrt(np.mean(after[rows] ** 2)) * scale),
        )
        offset += len(window)
    return rms


def warnings(
    names: Sequence[str],
    estimates: Array,
    std_errors: Array,
    column_norms: Array,
    relative: Array,
    lower: Array,
    initial: Sequence[float],
    correlation: Array,
) -> list[str]:
    warnings = []
    for j, name in enumerate(names):
        relative_error = std_errors[j] / abs(estimates[j]) if estimates[j] else math.inf
        if column_norms[j] < 1e-6 * column_norms.max() or relative_error > UNEXCITED_RELATIVE_ERROR:
            warnings.append(
                f"{name} is not excited by the data (relative standard error "
                f"{100 * relative_error:.0f} %): fix it, or record a richer excitation"
            )
        elif relative[j] == lower[j] and initial[j] != 0.0:
            warnings.append(f"{name} ended on its bound ({estimates[j]:.4g}): the model may lack a term")
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if abs(correlation[i, j]) > 0.95:
                warnings.append(
                    f"{names[i]} and {names[j]} are correlated ({correlation[i, j]:+.3f}): the data "
                    "hardly tells them apart"
                )
    return warnings


def report(
    problem: OutputErrorProblem, z: Array, first: Array, initial: Sequence[float], before: Array, lower: Array
) -> Identification:
    """The identification at the solution z: standard errors and correlation from the Jacobian there,
    the condition number of its coefficient columns normalised, residuals and warnings; `first` is
    the equation error's estimate and `before` the residuals with the base parameters (relative)."""
    names, reference, layout = problem.names, problem.reference, problem.layout
    p = len(names)
    after = problem.residuals(z)
    full = problem.jacobian(z)
    variance = float(after @ after) / max(1, len(after) - len(z))
    try:
        covariance = variance * np.linalg.pinv(full.T @ full)
    except np.linalg.LinAlgError:
        covariance = np.full((len(z), len(z)), np.inf)
    std = np.sqrt(np.abs(np.diag(covariance)))[:p]
    with np.errstate(invalid="ignore", divide="ignore"):
        correlation = covariance[:p, :p] / np.outer(std, std)
    coefficient_columns = full[:, :p]
    column_norms = np.linalg.norm(coefficient_columns, axis=0)
    normalised = coefficient_columns / np.where(column_norms > 0, column_norms, 1.0)
    singular = np.linalg.svd(normalised, compute_uv=False)
    condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else math.inf
    relative, bias, _ = layout.split(z)
    estimates = relative * reference
    std_errors = std * np.abs(reference)
    return Identification(
        names=names,
        initial=dict(zip(names, initial, strict=True)),
        equation_error=dict(zip(names, (first * reference).tolist(), strict=True)),
        estimates=dict(zip(names, estimates.tolist(), strict=True)),
        std_errors=dict(zip(names, std_errors.tolist(), strict=True)),
        correlation=correlation,
        condition_number=condition,
        residual_rms=residual_rms(problem.windows, before, after),
        warnings=warnings(names, estimates, std_errors, column_norms, relative, lower, initial, correlation),
        params=with_values(problem.base, names, estimates),
        nuisance={
            f"{problem.recording_names[i]}: gyro bias {rate}": float(bias[i, k])
            for i in layout.biased
            for k, rate in enumerate(RATES)
        },
        evaluations=problem.evaluations,
    )
