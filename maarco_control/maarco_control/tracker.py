"""The tracking controller of one vehicle: reference + law + allocation, one call per control cycle.

    from maarco_control.tracker import Tracker
    tracker = Tracker(VehicleModel())            # the controller's own model of the plant
    tracker.set_reference(Reference.from_poses(times, positions, quaternions))
    step = tracker.update(t, eta, nu)           # step.u = [T_L, T_R, b_L, b_R] [N]

With no reference yet it holds the first pose it is given (station keeping).
"""

from __future__ import annotations

import dataclasses

from maarco_control.allocation import Allocation, allocate
from maarco_control.law import DEFAULT_K, DEFAULT_LAMBDA, LawOutput, TrackingLaw
from maarco_control.reference import Reference
from maarco_sim.model import VehicleModel
from maarco_sim.model.kinematics import Array


@dataclasses.dataclass(frozen=True)
class ControlStep:
    """Everything one control cycle computed (what TrackingStatus carries)."""

    time: float  # [s]
    desired: tuple[Array, Array, Array]  # eta_d, eta_d_dot, eta_d_ddot
    law: LawOutput
    allocation: Allocation
    has_reference: bool  # False while holding station without a reference

    @property
    def u(self) -> Array:
        """Drive commands [T_L, T_R, b_L, b_R] [N], within limits."""
        return self.allocation.u


class Tracker:
    """Stateful controller: keeps the current reference (or station-keeping pose)."""

    def __init__(
        self,
        model: VehicleModel,
        lambda_gain: float | tuple[float, ...] | Array = DEFAULT_LAMBDA,
        k_gain: float | tuple[float, ...] | Array = DEFAULT_K,
    ) -> None:
        self.model = model
        self.law = TrackingLaw(model, lambda_gain, k_gain)
        self.reference: Reference | None = None
        self.has_reference = False

    def set_reference(self, reference: Reference) -> None:
        """Replace the reference at once."""
        self.reference = reference
        self.has_reference = True

    def update(self, t: float, eta: Array, nu: Array) -> ControlStep:
        """Commands for the state (eta [m, rad] in odom, nu [m/s, rad/s] in base_link) at t [s]."""
        if self.reference is None:
            self.reference = Reference.hold(eta, t)
        desired = self.reference.sample(t)
        law = self.law.body_form(eta, nu, *desired)
        coeff = self.model.coeff
        allocation = allocate(law.tau, eta[3], eta[4], self.model.params.d_hd, coeff.thrust_max, coeff.ballast_max)
        return ControlStep(t, desired, law, allocation, self.has_reference)
