"""Stage 2, output error: the model simulated open loop over windows of the recordings, each from
the recorded state at its start, against the measured channels. `OutputErrorProblem` holds the
residuals, their Jacobian and the parameter vector's layout for scipy.optimize.least_squares; all
windows and the Jacobian's perturbations are simulated in one batch (maarco_sim.model.batch)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from maarco_sim.model import VehicleModel, VehicleParams
from maarco_sim.model.batch import BatchModel
from maarco_sim.model.integrator import NonFiniteStateError
from maarco_sim.model.kinematics import Array
from maarco_twin.identification.equation_error import Smoothed
from maarco_twin.identification.recording import (
    ANGLES,
    CHANNELS,
    RATES,
    IdentificationError,
    Recording,
    Settings,
    with_values,
)


@dataclasses.dataclass(frozen=True)
class Windows:
    """The output-error windows of all recordings, stacked: window j starts at a grid stamp."""

    eta0: Array  # (W, 6) initial poses, from the smoothed measurements
    nu0: Array  # (W, 6) initial velocities
    inputs: Array  # (L, 4, W) held over each interval
    steps: Array  # (L, W) interval durations [s]
    measured: dict[str, tuple[Array, Array, Array, Array]]  # channel -> (window, interval index, weight, value)
    scale: dict[str, float]  # channel -> its normalising scale
    recording_of: Array  # (W,) which recording


def windows(recordings: Sequence[Recording], smoothed: Sequence[Smoothed], settings: Settings) -> Windows:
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
        raise IdentificationError(
            f"too little data: {total:.1f} s; identification needs at least two windows of {settings.window:g} s"
        )
    measured = {}
    scale = {}
    for channel, parts in picks.items():
        if not parts:
            continue
        window, interval, weight, value = (np.concatenate(column) for column in zip(*parts, strict=True))
        measured[channel] = (window.astype(int), interval, weight, value)
        spread = float(np.std(np.unwrap(value) if channel in ANGLES else value))
        scale[channel] = max(spread, 1e-3)
    return Windows(
        np.array(eta0),
        np.array(nu0),
        np.array(inputs).transpose(1, 2, 0),
        np.array(steps).T,
        measured,
        scale,
        np.array(owner),
    )


def simulate(models: Sequence[VehicleModel], windows: Windows, offsets: Sequence[Array], integrator_dt: float) -> Array:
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


def channel_values(states: Array, channel: str) -> Array:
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


def output_residuals(states: Array, windows: Windows, set_index: int, bias: Array) -> Array:
    """Scaled (simulated - measured) of every measurement, for the model set `set_index`;
    bias (n_recordings, 3): the gyros' biases added to the simulated rates."""
    width = len(windows.eta0)
    parts = []
    for channel, (window, interval, weight, value) in windows.measured.items():
        values = channel_values(states, channel)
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


BIAS_SCALE = 0.01  # a gyro bias's unit in the parameter vector [rad/s]
OFFSET_STEP = 1e-4  # the Jacobian's step of an initial-state offset, in its channel's scale [-]


class Layout:
    """The output error's parameter vector: [coefficients relative to their reference | gyro
    biases in BIAS_SCALE | each window's initial-state offsets in its channels' scales]."""

    def __init__(self, names: Sequence[str], recordings: Sequence[Recording], windows: Windows) -> None:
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


class OutputErrorProblem:
    """The output error of the quantities `names`, each relative to its `reference` value, with each
    biased gyro's bias and each window's initial-state offsets as nuisance parameters (the measured
    initial state is noisy: the errors-in-variables that would bias the estimates). The parameter
    vector z is `layout.join(relative, bias, offsets)`."""

    def __init__(
        self,
        recordings: Sequence[Recording],
        smoothed: Sequence[Smoothed],
        names: Sequence[str],
        base: VehicleParams,
        reference: Array,
        settings: Settings,
    ) -> None:
        self.names = tuple(names)
        self.recording_names = [r.name for r in recordings]
        self.base = base
        self.reference = reference
        self.settings = settings
        self.windows = windows(recordings, smoothed, settings)
        self.layout = Layout(names, recordings, self.windows)
        self.evaluations = 0  # of the residuals

    def start(self, relative: Array) -> Array:
        """z at the coefficients `relative`, no bias and no offsets."""
        layout = self.layout
        return layout.join(relative, np.zeros(layout.n_bias), np.zeros(layout.n_offsets))

    def bounds(self, lower: Array, upper: Array) -> tuple[Array, Array]:
        """least_squares' bounds of z from the coefficients' relative bounds (the nuisance ones free)."""
        free_bias, free_offsets = np.full(self.layout.n_bias, np.inf), np.full(self.layout.n_offsets, np.inf)
        return self.layout.join(lower, -free_bias, -free_offsets), self.layout.join(upper, free_bias, free_offsets)

    def simulate(self, relatives: Sequence[Array], offsets: Sequence[Array]) -> Array:
        """The windows under each set of relative coefficients with its offsets (see `simulate`)."""
        models = [VehicleModel(with_values(self.base, self.names, r * self.reference)) for r in relatives]
        try:
            return simulate(models, self.windows, offsets, self.settings.integrator_dt)
        except NonFiniteStateError:
            raise IdentificationError("the simulation diverged; fit fewer coefficients or shorten the window") from None

    def residuals(self, z: Array) -> Array:
        """Scaled simulated - measured of every measurement at z."""
        relative, bias, offsets = self.layout.split(z)
        self.evaluations += 1
        return output_residuals(self.simulate([relative], [offsets]), self.windows, 0, bias)

    def jacobian(self, z: Array) -> Array:
        """d residuals / dz by forward differences, every perturbation simulated in one batch."""
        layout, windows = self.layout, self.windows
        relative, bias, offsets = layout.split(z)
        p = len(self.names)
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
        states = self.simulate(sets, [offsets] * (1 + p) + shifted_offsets)
        r0 = output_residuals(states, windows, 0, bias)
        columns = [(output_residuals(states, windows, j + 1, bias) - r0) / delta[j] for j in range(p)]
        for k in range(layout.n_bias):  # a gyro bias shifts its recording's rates: no simulation needed
            shifted_bias = bias.copy()
            shifted_bias[layout.biased[k // 3], k % 3] += BIAS_SCALE
            columns.append(output_residuals(states, windows, 0, shifted_bias) - r0)
        offset_columns = np.zeros((len(r0), len(windows.eta0) * len(layout.free)))
        for i in range(len(layout.free)):
            change = (output_residuals(states, windows, 1 + p + i, bias) - r0) / OFFSET_STEP
            rows = np.arange(len(r0))
            offset_columns[rows, layout.row_window * len(layout.free) + i] = change  # window-major, as split
        return np.column_stack([*columns, offset_columns]) if columns else offset_columns
