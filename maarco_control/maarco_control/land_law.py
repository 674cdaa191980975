"""The land tracking law: a slip-aware kinematic controller for the two screws on the ground
(docs/control.md, On the ground). No ROS.

Kinematics. With the mean rate m = (n_L + n_R)/2 and the half difference d = (n_L - n_R)/2 of the
screws' rates [rev/s] (positive rates drive forward), the body velocities on the ground are

    u = a m,            a = p (1 - s)          [m/rev]: the lead p less the slip s
    (v, r) = (g_v, g_r) d                       [m/rev, rad/rev]

A difference rolls the drums sideways (g_v, up to 2 pi R on firm ground and ice) and turns the
hull (g_r, down to -p / d_hd, the blades' kinematics, in snow and loose soil): co-rotation and a
rate difference are the same input, so of (u, v, r) the rover controls u and one combination of
v and r. Hence two modes:

- STEER (forward and steer): heading and the lateral error through it, as Kanayama et al. (1990)
  do for a wheeled robot, r* = r_d + k_heading sin(e_psi) + k_lateral u_d e_y; the sideways drift
  g_v d is a disturbance the feedback removes;
- CRAB: the sideways velocity, v* = v_d + k_crab e_y, heading not held.

A ground that rolls the drums instead of turning the hull (sandy loam, clay, ice: docs/control.md)
cannot turn the vehicle on the spot, and STEER there rolls it away from the corner. So in `auto`
the law watches its measured turn response while it steers, and once that is below `turn_min` of
the blades' no-slip p / d_hd it crabs from then on (`LandLaw.choose`): it holds x and y and lets
the heading go, until it next takes over.

`GroundResponse` estimates a, g_v and g_r online (exponentially weighted least squares against a
prior), which is what makes the law slip-aware: on a ground that turns little the steering asks
for more difference, and a slipping screw is driven faster. The rates are scaled together within
the screws' limit and slewed (bumpless: they start from the measured rates when the law takes
over).
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Sequence

import numpy as np

from maarco_control.parameters import CONTROLLER_NODE_PARAMETERS
from maarco_sim.model.kinematics import Array


class LandMode(enum.IntEnum):
    """Which combination of (v, r) the law drives (maarco_msgs/TrackingStatus.LAND_MODE_*)."""

    OFF = 0  # the water law drives (thrust commands)
    STEER = 1
    CRAB = 2


def _default(name: str) -> float:
    return float(CONTROLLER_NODE_PARAMETERS.default(name))


@dataclasses.dataclass(frozen=True)
class LandGains:
    """The land law's gains and limits (defaults: controller_node's land_* parameters)."""

    k_along: float = _default("land_k_along")  # [1/s] along-track position error to forward speed
    k_lateral: float = _default("land_k_lateral")  # [1/m^2] STEER: lateral error times the path's speed to yaw rate
    k_heading: float = _default("land_k_heading")  # [1/s] STEER: sin(heading error) to yaw rate
    k_crab: float = _default("land_k_crab")  # [1/s] CRAB: lateral position error to sideways speed
    rate_max: float = _default("land_rate_max")  # [rev/s] largest screw rate commanded
    rate_slew: float = _default("land_rate_slew")  # [rev/s^2] largest change of a commanded rate per second
    estimate_time: float = _default("land_estimate_time")  # [s] the ground response's memory
    prior_weight: float = _default("land_prior_weight")  # [rev^2/s] the no-slip prior's weight
    turn_min: float = _default("land_turn_min")  # [-] auto: a measured turn below this of p / d_hd: crab


@dataclasses.dataclass(frozen=True)
class GroundPrior:
    """The ground response assumed before any is measured: the blades' no-slip kinematics."""

    advance: float  # a [m/rev]
    sideways: float  # g_v [m/rev]
    turn: float  # g_r [rad/rev]

    @classmethod
    def no_slip(cls, lead: float, blade_radius: float, half_track: float, mode: LandMode) -> GroundPrior:
        """a = p; STEER: the hull turns as the blades say (g_r = -p / d_hd), CRAB: the drums roll
        (g_v = 2 pi R). lead p [m/rev], blade radius R [m], half track d_hd [m]."""
        if mode == LandMode.CRAB:
            return cls(lead, 2.0 * math.pi * blade_radius, 0.0)
        return cls(lead, 0.0, -lead / half_track)

    def mirrored(self) -> GroundPrior:
        """Upside down under ice, as the law sees it (its v and r in a frame with z up): the drums
        push on the same side of the body as on the ground, so body y and yaw turn over and g_v
        and g_r change sign; a stays."""
        return GroundPrior(self.advance, -self.sideways, -self.turn)


class GroundResponse:
    """Online estimates of a, g_v and g_r: each the ratio of exponentially weighted sums of
    command times response and command squared, with the prior's weight added (so it is the prior
    until the screws are driven, and it forgets in `estimate_time`)."""

    def __init__(self, prior: GroundPrior, gains: LandGains) -> None:
        self.prior, self.gains = prior, gains
        self.sums = (0.0,) * 5  # m u, m^2, d v, d r, d^2 (weighted by dt [s]); floats: a cycle is a few of them

    def reset(self, prior: GroundPrior) -> None:
        self.prior = prior
        self.sums = (0.0,) * 5

    def update(self, mean_rate: float, half_difference: float, u: float, v: float, r: float, dt: float) -> None:
        """The rates [rev/s] commanded over the last dt [s] and the body velocities they gave [m/s, rad/s]."""
        m, d = mean_rate, half_difference
        decay = math.exp(-dt / self.gains.estimate_time)
        mu, mm, dv, dr, dd = self.sums
        self.sums = (
            decay * mu + dt * m * u,
            decay * mm + dt * m * m,
            decay * dv + dt * d * v,
            decay * dr + dt * d * r,
            decay * dd + dt * d * d,
        )

    @property
    def advance(self) -> float:
        """a = p (1 - s) [m/rev]."""
        w = self.gains.prior_weight
        return (self.sums[0] + w * self.prior.advance) / (self.sums[1] + w)

    @property
    def sideways(self) -> float:
        """g_v [m/rev]."""
        w = self.gains.prior_weight
        return (self.sums[2] + w * self.prior.sideways) / (self.sums[4] + w)

    @property
    def turn(self) -> float:
        """g_r [rad/rev]."""
        w = self.gains.prior_weight
        return (self.sums[3] + w * self.prior.turn) / (self.sums[4] + w)


@dataclasses.dataclass(frozen=True)
class LandOutput:
    """One cycle of the land law."""

    rates: Array  # [n_L, n_R] [rev/s], within rate_max and the slew
    error: Array  # [e_x, e_y, e_psi]: the desired pose less the pose, in the body frame [m, m, rad]
    velocity: Array  # the body velocity asked for, [u*, v*, r*] [m/s, m/s, rad/s]
    saturated: tuple[bool, bool]  # the rates asked for were scaled down to rate_max


def wrap(angle: float) -> float:
    """The angle in (-pi, pi] [rad]."""
    return math.atan2(math.sin(angle), math.cos(angle))


class LandLaw:
    """The land law of one vehicle; call `start` when it takes over, then `update` each cycle."""

    def __init__(self, lead: float, blade_radius: float, half_track: float, gains: LandGains | None = None) -> None:
        """lead p [m/rev], blade radius R [m] (the blades' tips), half track d_hd [m]."""
        self.lead, self.blade_radius, self.half_track = lead, blade_radius, half_track
        self.gains = gains or LandGains()
        self.mode = LandMode.STEER
        self.under_ice = False  # upside down (against an ice sheet's underside): the prior mirrored
        self.response = GroundResponse(self._prior(self.mode), self.gains)
        self.rates = (0.0, 0.0)  # the last commanded rates [rev/s]
        self.time: float | None = None  # of the last update [s]
        self.cannot_turn = False  # steering measured a turn response below turn_min: auto crabs

    def _prior(self, mode: LandMode) -> GroundPrior:
        prior = GroundPrior.no_slip(self.lead, self.blade_radius, self.half_track, mode)
        return prior.mirrored() if self.under_ice else prior

    def start(self, measured_rates: tuple[float, float]) -> None:
        """The law takes over from the screws' measured rates [rev/s]: its first update holds them,
        the next ones slew from them (no jump); the estimates restart."""
        self.rates = (float(measured_rates[0]), float(measured_rates[1]))
        self.time = None
        self.cannot_turn = False
        self.response.reset(self._prior(self.mode))

    def choose(self, psi_d: float, desired_rate: Sequence[float]) -> LandMode:
        """`auto`'s mode: CRAB once the ground has been found not to turn the hull, else
        `choose_mode`'s."""
        return LandMode.CRAB if self.cannot_turn else choose_mode(psi_d, desired_rate)

    def update(
        self,
        t: float,
        pose: Sequence[float],
        velocity: Sequence[float],
        desired: Sequence[float],
        desired_rate: Sequence[float],
        mode: LandMode,
        under_ice: bool = False,
    ) -> LandOutput:
        """Rates for the planar pose [x, y, psi] (odom) and planar velocity [u, v, r] at t [s], to
        follow the desired pose [x_d, y_d, psi_d] and its rate (odom). The velocity is base_link's
        on the ground; `under_ice` (upside down, against an ice sheet's underside) it is in the
        frame of body x with z up, v and r of base_link negated, and the prior is mirrored."""
        gains = self.gains
        dt = 0.0 if self.time is None else t - self.time
        self.time = t
        x, y, psi = pose
        n_left, n_right = self.rates
        if mode != self.mode or under_ice != self.under_ice:  # its own prior, no jump in the rates
            self.mode, self.under_ice = mode, under_ice
            self.response.reset(self._prior(mode))
        elif dt > 0.0:
            u, v, r = velocity
            self.response.update(0.5 * (n_left + n_right), 0.5 * (n_left - n_right), u, v, r, dt)
            if mode == LandMode.STEER and abs(self.response.turn) < gains.turn_min * self.lead / self.half_track:
                self.cannot_turn = True
        c, s = math.cos(psi), math.sin(psi)
        dx, dy = desired[0] - x, desired[1] - y
        e_x, e_y, e_psi = c * dx + s * dy, -s * dx + c * dy, wrap(desired[2] - psi)
        # The path's velocity in the body frame.
        u_d = c * desired_rate[0] + s * desired_rate[1]
        v_d = -s * desired_rate[0] + c * desired_rate[1]
        r_d = desired_rate[2]
        u_star = u_d * math.cos(e_psi) + gains.k_along * e_x
        if mode == LandMode.CRAB:
            v_star = v_d + gains.k_crab * e_y
            r_star = 0.0
            difference = v_star / _away_from_zero(self.response.sideways, 0.05 * self.prior_scale(mode))
        else:
            v_star = 0.0
            r_star = r_d + gains.k_heading * math.sin(e_psi) + gains.k_lateral * u_d * e_y
            difference = r_star / _away_from_zero(self.response.turn, 0.05 * self.prior_scale(mode))
        mean = u_star / _away_from_zero(self.response.advance, 0.05 * self.lead)
        wanted_left, wanted_right = mean + difference, mean - difference
        scale = min(1.0, gains.rate_max / max(abs(wanted_left), abs(wanted_right), 1e-12))
        step = gains.rate_slew * dt  # (0 at the first update after start: the measured rates held)
        n_left += min(max(wanted_left * scale - n_left, -step), step)
        n_right += min(max(wanted_right * scale - n_right, -step), step)
        self.rates = (n_left, n_right)
        saturated = (scale < 1.0 and wanted_left != 0.0, scale < 1.0 and wanted_right != 0.0)
        error, asked = np.array([e_x, e_y, e_psi]), np.array([u_star, v_star, r_star])
        return LandOutput(np.array(self.rates), error, asked, saturated)

    def prior_scale(self, mode: LandMode) -> float:
        """The size of the no-slip response of the mode's combination: 2 pi R or p / d_hd."""
        return 2.0 * math.pi * self.blade_radius if mode == LandMode.CRAB else self.lead / self.half_track


def _away_from_zero(value: float, smallest: float) -> float:
    """value, or +-smallest when it is nearer zero than that (its sign kept; + for 0)."""
    if abs(value) >= smallest:
        return value
    return -smallest if value < 0.0 else smallest


def choose_mode(psi_d: float, desired_rate: Sequence[float]) -> LandMode:
    """The mode a reference asks for: CRAB where the path moves sideways to its own heading faster
    than along it (the heading held while it crabs), else STEER."""
    c, s = math.cos(psi_d), math.sin(psi_d)
    along = c * desired_rate[0] + s * desired_rate[1]
    across = -s * desired_rate[0] + c * desired_rate[1]
    return LandMode.CRAB if abs(across) > abs(along) + 1e-6 else LandMode.STEER
