"""Stage 1, equation error: the states smoothed and differentiated (Savitzky-Golay), and the
equation of motion M nu_dot + C(nu) nu + D(nu) nu + g(eta) = B(eta) G u, affine in every fitted
quantity, solved for them by linear least squares: the first estimate."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from scipy.signal import savgol_filter

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.dynamics import world_up_in_body
from maarco_sim.model.kinematics import Array
from maarco_twin.identification.recording import (
    ANGLES,
    CHANNELS,
    IdentificationError,
    Recording,
    Settings,
    bounds,
    with_values,
)


@dataclasses.dataclass(frozen=True)
class Smoothed:
    eta: Array  # (K + 1, 6) on the grid
    nu: Array  # (K + 1, 6)
    nu_dot: Array  # (K + 1, 6)
    inputs: Array  # (K + 1, 4): at each stamp the input ending there, smoothed alike (equation error)


def smoothed(recording: Recording, settings: Settings) -> Smoothed:
    grid = recording.grid
    step = float(np.median(np.diff(grid)))
    window = max(5, 2 * round(settings.smoothing / step / 2) + 1)
    if window > len(grid):
        raise IdentificationError(f"{recording.name}: too little data ({recording.duration:.2f} s) to smooth")
    columns = []
    for channel in CHANNELS:
        if channel not in recording.channels:
            if channel in ("x", "y"):
                columns.append(np.zeros_like(grid))  # the dynamics do not depend on them
                continue
            raise IdentificationError(f"{recording.name}: no {channel} measurement")
        times, values = recording.channels[channel]
        if channel in ANGLES:
            values = np.unwrap(values)
        columns.append(np.interp(grid, times, values))
    states = np.column_stack(columns)
    smooth = savgol_filter(states, window, 3, axis=0)
    nu_dot = savgol_filter(states[:, 6:], window, 3, deriv=1, delta=step, axis=0)
    held = np.vstack([recording.inputs[:1], recording.inputs])
    return Smoothed(smooth[:, :6], smooth[:, 6:], nu_dot, savgol_filter(held, window, 3, axis=0))


def equation_residuals(model: VehicleModel, s: Smoothed) -> Array:
    """inverse dynamics - B(eta) G u at each grid sample (K + 1, 6) [N, N m]."""
    out = np.empty((len(s.inputs), 6))
    for k, (eta, nu, nu_dot, uk) in enumerate(zip(s.eta, s.nu, s.nu_dot, s.inputs, strict=True)):
        up = world_up_in_body(float(eta[3]), float(eta[4]))
        nu_list = nu.tolist()
        tau = model.inverse_dynamics(up, nu_list, nu_list, nu_dot.tolist())
        out[k] = np.asarray(tau) - model.input_matrix(eta) @ uk
    return out


def equation_error(smoothed: Sequence[Smoothed], names: Sequence[str], base: VehicleParams, reference: Array) -> Array:
    """The first estimate, relative to `reference`: linear least squares on the smoothed equation."""
    ones = np.ones(len(names))

    def residuals(relative: Array) -> Array:
        model = VehicleModel(with_values(base, names, (relative * reference).tolist()))
        parts = [equation_residuals(model, s) for s in smoothed]
        return np.vstack(parts)

    r0 = residuals(ones)
    columns = []
    for j in range(len(names)):
        shifted = ones.copy()
        shifted[j] += 0.5  # the equation is affine in each quantity: any step gives its column exactly
        columns.append((residuals(shifted) - r0) / 0.5)
    scale = np.sqrt(np.mean(r0**2, axis=0)) + 1e-12  # each DOF's equation in its own units
    jacobian = np.column_stack([(c / scale).ravel() for c in columns])
    solution, *_ = np.linalg.lstsq(jacobian, -(r0 / scale).ravel(), rcond=None)
    lower, upper = np.array([bounds(n, r) for n, r in zip(names, reference, strict=True)]).T
    return np.asarray(np.clip(ones + solution, lower, upper), dtype=float)
