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

import dataclasses
import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import savgol_filter

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.batch import BatchModel
from maarco_sim.model.coefficients import OVERRIDABLE
from maarco_sim.model.dynamics import _world_up_in_body
from maarco_sim.model.integrator import DEFAULT_STEP, NonFiniteStateError
from maarco_sim.model.kinematics import Array

GAINS = ("thrust_gain_left", "thrust_gain_right", "ballast_gain_left", "ballast_gain_right")
FITTABLE = (*OVERRIDABLE.names, "z_b", *GAINS)
"""What `identify` can estimate: any derived coefficient, z_b, and each drive's thrust and ballast gain."""
CHANNELS = ("x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r")
ANGLES = frozenset({"roll", "pitch", "yaw"})
RATES = ("p", "q", "r")
UNEXCITED_RELATIVE_ERROR = 0.25  # a relative standard error above this: not excited [-]


class IdentificationError(ValueError):
    """The data or the request cannot be identified from (the message says what is missing)."""


@dataclasses.dataclass(frozen=True)
class Recording:
    """One run: the inputs held between grid stamps, and the measured channels at their own stamps.

    grid: (K + 1,) stamps [s], about uniform; inputs: (K, 4) [T_L, T_R, b_L, b_R] [N], input k
    held over (grid[k], grid[k + 1]]; channels: name (of CHANNELS) -> (times [s], values [m, rad,
    m/s, rad/s]), eta in odom and nu in base_link. gyro_bias: p, q, r come from a gyro whose
    constant bias is to be fitted too."""

    name: str
    grid: Array
    inputs: Array
    channels: Mapping[str, tuple[Array, Array]]
    gyro_bias: bool = False

    @classmethod
    def from_states(cls, name: str, odom_t: Array, eta: Array, nu: Array, input_t: Array, inputs: Array) -> Recording:
        """From odometry (eta, nu at odom_t) and the applied inputs, each held over the step that
        ends at its stamp (DriveState's convention, as `maarco_sim.replay`)."""
        odom_t, input_t = np.asarray(odom_t, dtype=float), np.asarray(input_t, dtype=float)
        if len(odom_t) < 3 or len(input_t) == 0:
            raise IdentificationError(
                f"{name}: needs odometry and inputs, got {len(odom_t)} and {len(input_t)} messages"
            )
        index = np.minimum(np.searchsorted(input_t, odom_t[1:] - 1e-9), len(input_t) - 1)
        states = np.column_stack([eta, nu])
        channels = {c: (odom_t, states[:, i]) for i, c in enumerate(CHANNELS)}
        return cls(name, odom_t, np.asarray(inputs, dtype=float)[index], channels)

    @property
    def duration(self) -> float:
        return float(self.grid[-1] - self.grid[0])


@dataclasses.dataclass(frozen=True)
class Settings:
    """How the fit runs."""

    window: float = 5.0  # output-error windows [s]
    smoothing: float = 0.3  # Savitzky-Golay window for the states and their derivatives [s]
    integrator_dt: float = 2.0 * DEFAULT_STEP  # RK4 step [s]: 10 ms is within 1e-8 of the simulator's 5 ms
    max_evaluations: int = 40  # of the output-error residual
    equation_error_only: bool = False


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


def parameter_values(params: VehicleParams, names: Sequence[str]) -> list[float]:
    """The values of the fittable quantities `names` in a parameter set."""
    coefficients = VehicleModel(params).coefficients()
    gains = (*params.thrust_gain, *params.ballast_gain)
    return [params.z_b if n == "z_b" else gains[GAINS.index(n)] if n in GAINS else coefficients[n] for n in names]


def with_values(params: VehicleParams, names: Sequence[str], values: Sequence[float]) -> VehicleParams:
    """The parameter set with the fittable quantities `names` set to `values`."""
    coefficients = dict(params.coefficients)
    gains = list((*params.thrust_gain, *params.ballast_gain))
    z_b = params.z_b
    for name, value in zip(names, values, strict=True):
        if name == "z_b":
            z_b = float(value)
        elif name in GAINS:
            gains[GAINS.index(name)] = float(value)
        else:
            coefficients[name] = float(value)
    return params.replace(
        z_b=z_b, thrust_gain=tuple(gains[:2]), ballast_gain=tuple(gains[2:]), coefficients=coefficients
    )


def check_names(names: Sequence[str]) -> None:
    """IdentificationError naming a quantity that cannot be fitted, or one given twice."""
    unknown = [n for n in names if n not in FITTABLE]
    if unknown:
        raise IdentificationError(
            f"cannot fit {', '.join(unknown)}: not a coefficient; fittable: {', '.join(FITTABLE)}"
        )
    if len(set(names)) != len(names) or not names:
        raise IdentificationError(f"give each quantity to fit once, at least one: got {list(names)}")


def _bounds(name: str, reference: float) -> tuple[float, float]:
    """Bounds of the relative value s = theta / reference: the sign constraints of the quantity."""
    if name in OVERRIDABLE.positive or name in GAINS:
        return (1e-3, np.inf)
    return (0.0, np.inf)  # z_b >= 0; hydrodynamic derivatives <= 0 (their reference is negative)


# --- the state estimate on the grid --------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Smoothed:
    eta: Array  # (K + 1, 6) on the grid
    nu: Array  # (K + 1, 6)
    nu_dot: Array  # (K + 1, 6)
    inputs: Array  # (K + 1, 4): at each stamp the input ending there, smoothed alike (equation error)


def _smoothed(recording: Recording, settings: Settings) -> _Smoothed:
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
    return _Smoothed(smooth[:, :6], smooth[:, 6:], nu_dot, savgol_filter(held, window, 3, axis=0))


# --- stage 1: equation error ---------------------------------------------------------------------


def _equation_residuals(model: VehicleModel, s: _Smoothed) -> Array:
    """inverse dynamics - B(eta) G u at each grid sample (K + 1, 6) [N, N m]."""
    out = np.empty((len(s.inputs), 6))
    for k, (eta, nu, nu_dot, uk) in enumerate(zip(s.eta, s.nu, s.nu_dot, s.inputs, strict=True)):
        up = _world_up_in_body(float(eta[3]), float(eta[4]))
        nu_list = nu.tolist()
        tau = model.inverse_dynamics(up, nu_list, nu_list, nu_dot.tolist())
        out[k] = np.asarray(tau) - model.input_matrix(eta) @ uk
    return out


def _equation_error(smoothed: Sequence[_Smoothed], names: Sequence[str], base: VehicleParams,
                    reference: Array) -> Array:  # fmt: skip
    """The first estimate, relative to `reference`: linear least squares on the smoothed equation."""
    ones = np.ones(len(names))

    def residuals(relative: Array) -> Array:
        model = VehicleModel(with_values(base, names, (relative * reference).tolist()))
        parts = [_equation_residuals(model, s) for s in smoothed]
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
    lower, upper = np.array([_bounds(n, r) for n, r in zip(names, reference, strict=True)]).T
    return np.asarray(np.clip(ones + solution, lower, upper), dtype=float)


# --- stage 2: output error -----------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class _Windows:
    """The output-error windows of all recordings, stacked: window j starts at a grid stamp."""

    eta0: Array  # (W, 6) initial poses, from the smoothed measurements
    nu0: Array  # (W, 6) initial velocities
    inputs: Array  # (L, 4, W) held over each interval
    steps: Array  # (L, W) interval durations [s]
    measured: dict[str, tuple[Array, Array, Array, Array]]  # channel -> (window, interval index, weight, value)
    scale: dict[str, float]  # channel -> its normalising scale
    recording_of: Array  # (W,) which recording


def _windows(recordings: Sequence[Recording], smoothed: Sequence[_Smoothed], settings: Settings) -> _Windows:
    step = float(np.median(np.concatenate([np.diff(r.grid) for r in recordings])))
    length = max(1, round(settings.window / step))
    eta0: list[Array] = []
    nu0: list[Array] = []
    inputs: list[Array] = []
    steps: list[Array] = []
    owner: list[int] = []
    picks: dict[str, list[tuple[Array, Array, Array, Array]]] = {c: [] for c in CHANNELS}
    for number, (recording, s) in enumerate(zip(recordings, smoothed, strict=True)):
        for start in range(0, len(recording.grid) - length, length):
            j = len(eta0)
            eta0.append(s.eta[start])
            nu0.append(s.nu[start])
            inputs.append(recording.inputs[start : start + length])
            times = recording.grid[start : start + length + 1]
            steps.append(np.diff(times))
            owner.append(number)
            for channel, (t, values) in recording.channels.items():
                inside = (t > times[0]) & (t <= times[-1])
                interval = np.clip(np.searchsorted(times, t[inside]) - 1, 0, length - 1)
                weight = (t[inside] - times[interval]) / (times[interval + 1] - times[interval])
                picks[channel].append((np.full(inside.sum(), j), interval, weight, values[inside]))
    if len(eta0) < 2:
        total = sum(r.duration for r in recordings)
        raise IdentificationError(f"too little data: {total:.1f} s; identification needs at least two windows of "
                                  f"{settings.window:g} s")  # fmt: skip
    measured = {}
    scale = {}
    for channel, parts in picks.items():
        if not parts:
            continue
        window, interval, weight, value = (np.concatenate(column) for column in zip(*parts, strict=True))
        measured[channel] = (window.astype(int), interval, weight, value)
        spread = float(np.std(np.unwrap(value) if channel in ANGLES else value))
        scale[channel] = max(spread, 1e-3)
    return _Windows(np.array(eta0), np.array(nu0), np.array(inputs).transpose(1, 2, 0), np.array(steps).T, measured,
                    scale, np.array(owner))  # fmt: skip


def _simulate(
    models: Sequence[VehicleModel], windows: _Windows, offsets: Sequence[Array], integrator_dt: float
) -> Array:
    """States (L + 1, 13, S W) of every window under each of the S models (model-major columns),
    each set s from the windows' initial states plus offsets[s] (W, 12) in [eta, nu]."""
    sets = len(models)
    width = len(windows.eta0)
    batch = BatchModel([m for m in models for _ in range(width)])
    starts = np.concatenate([np.column_stack([windows.eta0, windows.nu0]) + offset for offset in offsets])
    x = batch.initial_state(starts[:, :6], starts[:, 6:])
    substeps = max(1, math.ceil(float(windows.steps.max()) / integrator_dt - 1e-9))
    states = [x]
    for k in range(windows.inputs.shape[0]):
        u = np.tile(windows.inputs[k], sets)
        h = np.tile(windows.steps[k], sets) / substeps
        for _ in range(substeps):
            x = batch.step(x, u, h)
        states.append(x)
    return np.array(states)


def _channel_values(states: Array, channel: str) -> Array:
    """(L + 1, N) of one channel from simulated states (L + 1, 13, N)."""
    index = CHANNELS.index(channel)
    if index < 3:
        return states[:, index]
    if index >= 6:
        return states[:, 7 + index - 6]
    w, x, y, z = states[:, 3], states[:, 4], states[:, 5], states[:, 6]
    if channel == "roll":
        return np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    if channel == "pitch":
        return np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _output_residuals(states: Array, windows: _Windows, set_index: int, bias: Array) -> Array:
    """Scaled (simulated - measured) of every measurement, for the model set `set_index`;
    bias (n_recordings, 3): the gyros' biases added to the simulated rates."""
    width = len(windows.eta0)
    parts = []
    for channel, (window, interval, weight, value) in windows.measured.items():
        values = _channel_values(states, channel)
        column = set_index * width + window
        start, end = values[interval, column], values[interval + 1, column]
        if channel in ANGLES:  # across the +-pi seam the short way
            end = start + np.remainder(end - start + np.pi, 2.0 * np.pi) - np.pi
        simulated = start + weight * (end - start)
        if channel in RATES:
            simulated = simulated + bias[windows.recording_of[window], RATES.index(channel)]
        difference = simulated - value
        if channel in ANGLES:
            difference = np.remainder(difference + np.pi, 2.0 * np.pi) - np.pi
        parts.append(difference / windows.scale[channel])
    return np.concatenate(parts)


def identify(recordings: Sequence[Recording], names: Sequence[str], base: VehicleParams,
             settings: Settings = Settings()) -> Identification:  # fmt: skip
    """Estimate the quantities `names` (of FITTABLE) from the recordings, starting from `base`.

    Besides the coefficients the output error fits, as nuisance parameters, each window's initial
    state (the measured one is noisy: the errors-in-variables that would bias the estimates) and
    each biased gyro's bias."""
    check_names(names)
    names = tuple(names)
    if not recordings:
        raise IdentificationError("no recordings to identify from")
    initial = parameter_values(base, names)
    reference = np.array(
        [v if v != 0.0 else (0.01 if n == "z_b" else 1.0) for n, v in zip(names, initial, strict=True)]
    )
    smoothed = [_smoothed(r, settings) for r in recordings]
    windows = _windows(recordings, smoothed, settings)
    first = _equation_error(smoothed, names, base, reference)
    layout = _Layout(names, recordings, windows)
    p = len(names)
    lower, upper = np.array([_bounds(n, r) for n, r in zip(names, reference, strict=True)]).T

    def models_at(relatives: Sequence[Array]) -> list[VehicleModel]:
        return [VehicleModel(with_values(base, names, r * reference)) for r in relatives]

    def simulate(relatives: Sequence[Array], offsets: Sequence[Array]) -> Array:
        try:
            return _simulate(models_at(relatives), windows, offsets, settings.integrator_dt)
        except NonFiniteStateError:
            raise IdentificationError("the simulation diverged; fit fewer coefficients or shorten the window") from None

    evaluations = [0]

    def residuals(z: Array) -> Array:
        relative, bias, offsets = layout.split(z)
        evaluations[0] += 1
        return _output_residuals(simulate([relative], [offsets]), windows, 0, bias)

    def jacobian(z: Array) -> Array:
        relative, bias, offsets = layout.split(z)
        delta = 1e-6 * np.maximum(1.0, np.abs(relative))
        shifted = [relative.copy() for _ in range(p)]
        for j in range(p):
            shifted[j][j] += delta[j]
        shifted_offsets = []
        for c in layout.free:  # one set per state component: every window's shifted at once
            offset = offsets.copy()
            offset[:, c] += OFFSET_STEP * layout.offset_scale[c]
            shifted_offsets.append(offset)
        sets = [relative, *shifted, *[relative] * len(shifted_offsets)]
        states = simulate(sets, [offsets] * (1 + p) + shifted_offsets)
        r0 = _output_residuals(states, windows, 0, bias)
        columns = [(_output_residuals(states, windows, j + 1, bias) - r0) / delta[j] for j in range(p)]
        for k in range(layout.n_bias):  # a gyro bias shifts its recording's rates: no simulation needed
            shifted_bias = bias.copy()
            shifted_bias[layout.biased[k // 3], k % 3] += BIAS_SCALE
            columns.append(_output_residuals(states, windows, 0, shifted_bias) - r0)
        offset_columns = np.zeros((len(r0), len(windows.eta0) * len(layout.free)))
        for i in range(len(layout.free)):
            change = (_output_residuals(states, windows, 1 + p + i, bias) - r0) / OFFSET_STEP
            rows = np.arange(len(r0))
            offset_columns[rows, layout.row_window * len(layout.free) + i] = change  # window-major, as split
        return np.column_stack([*columns, offset_columns]) if columns else offset_columns

    z0 = layout.join(first, np.zeros(layout.n_bias), np.zeros(layout.n_offsets))
    before = residuals(layout.join(np.ones(p), np.zeros(layout.n_bias), np.zeros(layout.n_offsets)))
    if settings.equation_error_only:
        z = z0
    else:
        low = layout.join(lower, -np.inf * np.ones(layout.n_bias), -np.inf * np.ones(layout.n_offsets))
        high = layout.join(upper, np.inf * np.ones(layout.n_bias), np.inf * np.ones(layout.n_offsets))
        fit = least_squares(residuals, z0, jac=jacobian, bounds=(low, high), x_scale=1.0, ftol=1e-12, xtol=1e-12,
                            gtol=1e-12, max_nfev=settings.max_evaluations)  # fmt: skip
        z = fit.x
    after = residuals(z)
    full = jacobian(z)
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
        residual_rms=_residual_rms(windows, before, after),
        warnings=_warnings(names, estimates, std_errors, column_norms, relative, lower, initial, correlation),
        params=with_values(base, names, estimates),
        nuisance={
            f"{recordings[i].name}: gyro bias {rate}": float(bias[i, k])
            for i in layout.biased
            for k, rate in enumerate(RATES)
        },
        evaluations=evaluations[0],
    )


BIAS_SCALE = 0.01  # a gyro bias's unit in the parameter vector [rad/s]
OFFSET_STEP = 1e-4  # the Jacobian's step of an initial-state offset, in its channel's scale [-]


class _Layout:
    """The output error's parameter vector: [coefficients relative to their reference | gyro
    biases in BIAS_SCALE | each window's initial-state offsets in its channels' scales]."""

    def __init__(self, names: Sequence[str], recordings: Sequence[Recording], windows: _Windows) -> None:
        self.p = len(names)
        self.biased = [i for i, r in enumerate(recordings) if r.gyro_bias]
        self.n_bias = 3 * len(self.biased)
        self.free = [CHANNELS.index(c) for c in CHANNELS if c in windows.measured]  # initial-state components
        self.offset_scale = np.zeros(12)
        for c in self.free:
            self.offset_scale[c] = windows.scale[CHANNELS[c]]
        self.width = len(windows.eta0)
        self.n_offsets = self.width * len(self.free)
        self.n_recordings = len(recordings)
        self.row_window = np.concatenate([window for window, *_ in windows.measured.values()])

    def join(self, relative: Array, bias: Array, offsets: Array) -> Array:
        return np.concatenate([relative, bias, offsets])

    def split(self, z: Array) -> tuple[Array, Array, Array]:
        """(relative coefficients, biases (recordings, 3) [rad/s], offsets (W, 12) [eta, nu])."""
        relative = z[: self.p]
        bias = np.zeros((self.n_recordings, 3))
        if self.biased:
            bias[self.biased] = z[self.p : self.p + self.n_bias].reshape(-1, 3) * BIAS_SCALE
        offsets = np.zeros((self.width, 12))
        scaled = z[self.p + self.n_bias :].reshape(self.width, len(self.free))
        offsets[:, self.free] = scaled * self.offset_scale[self.free]
        return relative, bias, offsets


def _residual_rms(windows: _Windows, before: Array, after: Array) -> dict[str, tuple[float, float]]:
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


def _warnings(names: Sequence[str], estimates: Array, std_errors: Array, column_norms: Array, relative: Array,
              lower: Array, initial: Sequence[float], correlation: Array) -> list[str]:  # fmt: skip
    warnings = []
    for j, name in enumerate(names):
        relative_error = std_errors[j] / abs(estimates[j]) if estimates[j] else math.inf
        if column_norms[j] < 1e-6 * column_norms.max() or relative_error > UNEXCITED_RELATIVE_ERROR:
            warnings.append(f"{name} is not excited by the data (relative standard error "
                            f"{100 * relative_error:.0f} %): fix it, or record a richer excitation")  # fmt: skip
        elif relative[j] == lower[j] and initial[j] != 0.0:
            warnings.append(f"{name} ended on its bound ({estimates[j]:.4g}): the model may lack a term")
    for i in range(len(names)):
        for j in range(i + 1, len(names)):
            if abs(correlation[i, j]) > 0.95:
                warnings.append(f"{names[i]} and {names[j]} are correlated ({correlation[i, j]:+.3f}): the data "
                                "hardly tells them apart")  # fmt: skip
    return warnings
