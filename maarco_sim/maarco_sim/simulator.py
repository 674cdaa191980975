"""The simulated vehicle as the simulator node runs it, without ROS: held commands, limits,
command timeout, actuator dynamics, injected drive faults and the integrator, on an
integer-nanosecond sim clock."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from maarco_ros.parameter_table import ParameterError
from maarco_ros.ros_time import seconds_to_ns
from maarco_sim.faults import HEALTHY, DriveFaults, FaultyDrives, parse_fault_schedule
from maarco_sim.model import (
    ActuatorDynamics,
    Actuators,
    Integrator,
    NonFiniteStateError,
    VehicleModel,
    VehicleState,
    clip_command,
)
from maarco_sim.model.current import Current
from maarco_sim.model.kinematics import Array
from maarco_sim.model.realism import RealismSettings
from maarco_sim.model.terrain import Medium
from maarco_sim.parameters import SIM_NODE_PARAMETERS
from maarco_sim.settings import actuator_dynamics, realism_settings
from maarco_sim.sim_config import SimConfig

if TYPE_CHECKING:
    from maarco_sim.model.batch import CompiledVehicle

Observer = Callable[[int, list[float], list[float]], None]  # (time [ns], state list [p, q, nu], applied u [N])


class GroundContact(NamedTuple):
    """What the drives feel of the ground, [left, right] (docs/terrain.md): in contact, the load [N],
    the deepest sinkage [m], the slip across the blades [-], the ground's torque on the drum [N m];
    and the belly's load [N]."""

    contact: tuple[bool, bool] = (False, False)
    load: tuple[float, float] = (0.0, 0.0)
    sinkage: tuple[float, float] = (0.0, 0.0)
    slip: tuple[float, float] = (0.0, 0.0)
    torque: tuple[float, float] = (0.0, 0.0)
    belly_load: float = 0.0


NO_CONTACT = GroundContact()


class SimulatorSnapshot(NamedTuple):
    """What a simulator reports at one instant (its odometry, drive state, health and markers,
    maarco_sim.outputs), picklable: headless runs send one a step to the process that writes the
    bag, where a replica of the same config is restored from it."""

    time_ns: int
    x: list[float]  # the state list: [p, q, nu], and the kernel's further rows with a real vehicle
    command_u: list[float]  # the held command [N], clipped
    saturated: list[bool]
    timed_out: bool
    rejected_commands: int
    failed_steps: int
    drive_input: list[float]  # what the actuators apply [N], faults included, before the kernel's drives
    faults: DriveFaults
    rate_command: tuple[float, float] | None
    mass_command: float
    mass_saturated: bool
    rejected_mass_commands: int
    current_velocity: list[float] | None  # the water current [m/s] in odom, with a real vehicle


class Simulator:
    """One vehicle: `command()` sets the held input, `advance()` integrates it in sim time."""

    def __init__(
        self,
        model: VehicleModel,
        initial_pose: Array | list[float],
        start_time_ns: int,
        integrator_dt: float = SIM_NODE_PARAMETERS.default("integrator_dt"),
        cmd_timeout: float = SIM_NODE_PARAMETERS.default("cmd_timeout"),
        actuator_dynamics: ActuatorDynamics | None = None,
        realism: RealismSettings | None = None,
        initial_velocity: Array | list[float] | None = None,
    ) -> None:
        """The paper's model, or with `realism` active the real vehicle's effects it switches on,
        stepped by the compiled kernel (maarco_sim.model.batch.CompiledVehicle: the state then also
        holds the drums' water [m^3], the screws' rates [rev/s] and the sliding mass's position [m]
        and velocity [m/s])."""
        if not (math.isfinite(cmd_timeout) and cmd_timeout > 0.0):
            raise ValueError(f"cmd_timeout must be a positive number of seconds, got {cmd_timeout!r}")
        self.model = model
        self.integrator = Integrator(model, integrator_dt)
        self.actuators = Actuators(model.coeff, actuator_dynamics)
        self.state = VehicleState.from_pose(initial_pose, initial_velocity)
        self._x = self.state.as_list()
        self.realism = realism if realism is not None else RealismSettings()
        self._vehicle: CompiledVehicle | None = None  # None: the paper's integrator
        self._state = np.empty(0)  # the kernel's state (19), with a real vehicle
        self.current: Current | None = None
        if self.realism.active:
            from maarco_sim.model.batch import CompiledVehicle, compile_vehicle_kernels  # Numba: only here

            compile_vehicle_kernels()
            self._vehicle = CompiledVehicle(model, self.realism)
            self._state = self._vehicle.initial_state(np.asarray(initial_pose, dtype=float), self.state.velocity)
            self._x = self._state.tolist()
            self.current = Current(self.realism.current)
        self.time_ns = start_time_ns
        self.cmd_timeout_ns = round(cmd_timeout * 1e9)
        self.command_u = [0.0, 0.0, 0.0, 0.0]  # clipped, held
        self.saturated = [False, False, False, False]
        self.last_command_ns: int | None = None
        self.rejected_commands = 0
        self.rate_command: tuple[float, float] | None = None  # the screws' held rates [rev/s], or None: thrust
        self.mass_command = 0.0  # the sliding mass's set-point [m], clipped, held
        self.mass_saturated = False  # the last set-point was clipped to +-x_s_max
        self.rejected_mass_commands = 0
        self.failed_steps = 0  # steps `step` held because their state was not finite
        self.timed_out = False
        self.observers: list[Observer] = []  # called after every integrator step: the sensors
        self.faults = HEALTHY
        self.fault_schedule: list[tuple[int, DriveFaults]] = []  # (sim time [ns], faults), in time order
        self._faulty: FaultyDrives | None = None  # None while healthy: the input goes through untouched
        self._faulty_applied = [0.0, 0.0, 0.0, 0.0]

    @classmethod
    def from_config(cls, config: SimConfig) -> Simulator:
        """sim_node's simulator: the vehicle at its initial state at start_time, the integrator step,
        command timeout, actuator dynamics, the real vehicle's effects and the fault schedule
        (ParameterError for a bad schedule)."""
        sim = cls(
            VehicleModel(config.vehicle),
            list(config.initial_pose),
            seconds_to_ns(config.start_time),
            config.integrator_dt,
            config.cmd_timeout,
            actuator_dynamics(config),
            realism_settings(config),
            list(config.initial_velocity),
        )
        try:
            sim.schedule_faults(parse_fault_schedule(config.fault_schedule), sim.time_ns)
        except ValueError as error:
            raise ParameterError(str(error)) from None
        return sim

    def schedule_faults(self, events: list[tuple[float, DriveFaults]], origin_ns: int) -> None:
        """Faults that act from given times: (seconds after origin_ns, faults), applied at the first
        integrator step that starts at or after each (the same in lockstep, realtime and headless)."""
        self.fault_schedule = sorted(((origin_ns + round(t * 1e9), f) for t, f in events), key=lambda e: e[0])

    def set_faults(self, faults: DriveFaults) -> None:
        """Inject faults (all healthy clears them), acting from the next step on."""
        self.faults = faults
        if self._vehicle is not None:  # the water's and the screws' faults act in the kernel
            self._vehicle.set_faults(faults.ballast_stuck, faults.ballast_leak, faults.drive_stopped)
        if not faults.active:
            self._faulty = None
            return
        p = self.model.params
        self._faulty = FaultyDrives(faults, self.applied, p.rho, p.g, self.model.coeff.ballast_max)
        self._faulty_applied = self._faulty.apply(self.actuators.applied, 0.0)

    def command(self, u: list[float]) -> bool:
        """Hold a new command [T_L, T_R, b_L, b_R] [N], clipped to the limits; a non-finite one is
        rejected (counted, the last valid command kept) and False returned."""
        if len(u) != 4 or not all(math.isfinite(v) for v in u):
            self.rejected_commands += 1
            return False
        self.command_u, self.saturated = clip_command(list(u), self.model.coeff)
        self._hold_rates(None)
        self.last_command_ns = self.time_ns
        self.timed_out = False
        return True

    def command_rates(self, command: list[float]) -> bool:
        """Hold a new rate command [n_L, n_R] [rev/s] and ballast [b_L, b_R] [N] (a DriveRateCommand):
        the screws' motors follow the rates, within +-screw_n_max (clipped and flagged as the
        thrusts' saturation), the ballast as command()'s. A non-finite one is rejected (counted, the
        last valid command kept) and False returned; False too, and nothing held, without screws."""
        if len(command) != 4 or not all(math.isfinite(v) for v in command):
            self.rejected_commands += 1
            return False
        screws = self.realism.screws
        if self._vehicle is None or screws is None:
            return False
        rates = [min(max(n, -screws.n_max), screws.n_max) for n in command[:2]]
        self.command_u, saturated = clip_command([0.0, 0.0, *command[2:]], self.model.coeff)
        self.saturated = [rates[0] != command[0], rates[1] != command[1], *saturated[2:]]
        self._hold_rates((rates[0], rates[1]))
        self.last_command_ns = self.time_ns
        self.timed_out = False
        return True

    def _hold_rates(self, rates: tuple[float, float] | None) -> None:
        """The screws follow these rates [rev/s] from the next step, or (None) their thrusts' set-points."""
        if rates != self.rate_command and self._vehicle is not None:
            self._vehicle.set_rate_commands(rates if rates is not None else (None, None))
        self.rate_command = rates

    def command_sliding_mass(self, position: float) -> bool:
        """Hold a new set-point [m] along body x for the sliding mass, clipped to +-x_s_max (and
        flagged); a non-finite one is rejected (counted, the last kept). False if rejected or the
        vehicle has no sliding mass (sim_node's sliding_mass off)."""
        if self._vehicle is None or self.realism.sliding_mass is None:
            return False
        if not math.isfinite(position):
            self.rejected_mass_commands += 1
            return False
        x_max = self.model.params.x_s_max
        self.mass_command = min(max(position, -x_max), x_max)
        self.mass_saturated = self.mass_command != position
        self._vehicle.set_mass_command(self.mass_command)
        return True

    @property
    def sliding_mass(self) -> tuple[float, float]:
        """The sliding mass's position [m] and velocity [m/s] along body x (0, 0 without it)."""
        return (self._x[17], self._x[18]) if self.realism.sliding_mass is not None else (0.0, 0.0)

    def step(self, duration_ns: int) -> NonFiniteStateError | None:
        """`advance` as sim_node runs it: a step whose state would not be finite leaves the state as it
        was while the clock moves on by duration_ns all the same (the node keeps publishing, at its
        pace); that error is returned, and counted in failed_steps. None: stepped."""
        try:
            self.advance(duration_ns)
        except NonFiniteStateError as error:
            self.failed_steps += 1
            self.time_ns += duration_ns
            return error
        return None

    def advance(self, duration_ns: int) -> None:
        """Integrate for duration_ns with the held command. After cmd_timeout without a valid
        command the thrust is zero and the ballast held. Raises NonFiniteStateError (the state
        then stays as it was)."""
        since = self.time_ns - (self.last_command_ns if self.last_command_ns is not None else self.time_ns)
        if since >= self.cmd_timeout_ns and not self.timed_out:
            self.timed_out = True
            self.command_u = [0.0, 0.0, *self.command_u[2:]]
            if self.rate_command is not None:  # rate-commanded screws stop
                self._hold_rates((0.0, 0.0))
        dt = self.integrator.dt
        steps = max(1, math.ceil(duration_ns * 1e-9 / dt - 1e-9))
        h = duration_ns * 1e-9 / steps
        x = self._x
        vehicle = self._vehicle
        for k in range(steps):
            if self.fault_schedule:
                step_start_ns = self.time_ns + duration_ns * k // steps
                while self.fault_schedule and self.fault_schedule[0][0] <= step_start_ns:
                    self.set_faults(self.fault_schedule.pop(0)[1])
            faulty = self._faulty
            u = self.actuators.update(self.command_u, h)
            if vehicle is not None:
                x = self._realistic_step(vehicle, u, h)
            else:
                if faulty is not None:
                    u = self._faulty_applied = faulty.apply(u, h)
                x = self.integrator.step_list(x, u, h)
            if self.observers:
                time_ns = self.time_ns + duration_ns * (k + 1) // steps
                for observe in self.observers:
                    observe(time_ns, x, u)
        self._x = x
        self.state = VehicleState.from_list(x)
        self.time_ns += duration_ns

    def _realistic_step(self, vehicle: CompiledVehicle, u: list[float], h: float) -> list[float]:
        """One step of the real vehicle's model: the current held over it, then stepped. With water
        ballast the water itself sticks or leaks (in the kernel); the thrust faults act on u."""
        assert self.current is not None
        faulty = self._faulty
        if faulty is not None:
            u = faulty.thrusts(u) if self.realism.water_ballast else faulty.apply(u, h)
        self._faulty_applied = u
        self._state = vehicle.step(self._state, np.array(u), h, self.current.velocity)
        self.current.step(h)
        return self._state.tolist()

    def snapshot(self) -> SimulatorSnapshot:
        """This instant, as its outputs report it (restore gives it to a replica)."""
        current = self.current.velocity.tolist() if self.current is not None else None
        drive_input = self._faulty_applied if self._faulty is not None else self.actuators.applied
        return SimulatorSnapshot(
            self.time_ns,
            list(self._x),
            list(self.command_u),
            list(self.saturated),
            self.timed_out,
            self.rejected_commands,
            self.failed_steps,
            list(drive_input),
            self.faults,
            self.rate_command,
            self.mass_command,
            self.mass_saturated,
            self.rejected_mass_commands,
            current,
        )

    def restore(self, snapshot: SimulatorSnapshot) -> None:
        """Take on a snapshot of a simulator of the same config: this one then reports as that one
        did at that instant (every output of maarco_sim.outputs the same). The memory of the
        dynamics behind it (actuator lags, the current's noise, the fault schedule) is not carried:
        a restored simulator is for reporting, not for stepping on."""
        s = snapshot
        self.time_ns = s.time_ns
        self._x = list(s.x)
        self.state = VehicleState.from_list(self._x)
        if s.faults != self.faults:
            self.set_faults(s.faults)
        self.actuators.applied = list(s.drive_input)
        self._faulty_applied = list(s.drive_input)
        self.command_u, self.saturated = list(s.command_u), list(s.saturated)
        self.timed_out, self.rejected_commands, self.failed_steps = s.timed_out, s.rejected_commands, s.failed_steps
        self._hold_rates(s.rate_command)
        self.mass_saturated, self.rejected_mass_commands = s.mass_saturated, s.rejected_mass_commands
        if self._vehicle is not None:
            assert self.current is not None and s.current_velocity is not None
            self._state = np.array(self._x)
            self.current.velocity = np.array(s.current_velocity)
            if s.mass_command != self.mass_command:
                self._vehicle.set_mass_command(s.mass_command)
        self.mass_command = s.mass_command

    @property
    def ground_contact(self) -> GroundContact:
        """What the drives feel of the ground now (NO_CONTACT without one)."""
        if self._vehicle is None or self.realism.ground is None:
            return NO_CONTACT
        r = self._vehicle.ground_report(self._state).tolist()
        return GroundContact((r[0] != 0.0, r[5] != 0.0), (r[1], r[6]), (r[2], r[7]), (r[3], r[8]), (r[4], r[9]), r[10])

    def medium(self, contact: GroundContact | None = None) -> Medium:
        """Where the vehicle is: on the ground (ICE if it is rigid; UNDER_ICE against an ice
        sheet's underside) while a drive or the belly bears on it, else by the hull's volume under
        water (all: WATER, some: SURFACE, none: AIR). `contact`: ground_contact, if already at hand."""
        contact = self.ground_contact if contact is None else contact
        ground = self.realism.ground
        if ground is not None and (any(contact.contact) or contact.belly_load > 0.0):
            if ground.sheet is not None and ground.sheet.below(self._x[2]):
                return Medium.UNDER_ICE
            under = ground.material_at(self._x[2], self._x[0], self._x[1])  # (a region's, where it holds the vehicle)
            return Medium.ICE if under.rigid else Medium.GROUND
        if self._vehicle is None:
            return Medium.WATER
        fraction = self._vehicle.immersed_fraction(self._state)
        return Medium.WATER if fraction >= 1.0 else Medium.SURFACE if fraction > 0.0 else Medium.AIR

    @property
    def realistic(self) -> bool:
        """The real vehicle's model runs (some realism switch is on), not the paper's."""
        return self._vehicle is not None

    def body_acceleration(self, x: list[float], u: list[float]) -> list[float]:
        """nu_dot [m/s^2, rad/s^2] of the real vehicle's model at the state list x under u (the IMU's)."""
        assert self._vehicle is not None and self.current is not None
        return self._vehicle.derivative(np.array(x), np.array(u), self.current.velocity)[7:13].tolist()  # type: ignore[no-any-return]

    @property
    def fills(self) -> list[float]:
        """Each drum's water, 0 empty to 1 full: the state with water ballast, else what the ideal
        ballast force stands for (neutral half full, lighter emptier)."""
        if self._vehicle is not None and self.realism.water_ballast:
            v_cyl = self._vehicle.v_cyl
            return [v / v_cyl for v in self._x[13:15]]
        ballast_max = self.model.coeff.ballast_max
        return [0.5 - b / (2.0 * ballast_max) for b in self.applied[2:]]

    @property
    def screw_rates(self) -> list[float]:
        """The screws' rotation rates [rev/s], [left, right] (0 with ideal force drives)."""
        return self._x[15:17] if self.realism.screws is not None else [0.0, 0.0]

    @property
    def applied(self) -> list[float]:
        """The input the drives apply now [N], faults included; with screws the thrust at their
        rates, with water ballast the drums' static net buoyancy -rho g (V_i - V_cyl / 2)."""
        u = self._faulty_applied if self._faulty is not None else self.actuators.applied
        if self._vehicle is not None:
            assert self.current is not None
            return self._vehicle.applied(self._state, np.array(u), self.current.velocity)
        return u
