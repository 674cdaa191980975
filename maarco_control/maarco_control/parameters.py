"""The parameter table of `controller_node` (ROS-free): the vehicle's keys (the controller's own
model of the plant, which a node section can make deliberately wrong), then the controller's.

`controller_node` declares exactly these; `--headless`, the ROS-free closed loop and the shipped
`config/controller.yaml` read the same table (a test checks the YAML against it).
"""

from __future__ import annotations

from maarco_ros.common_parameters import RECORDER_WAIT_MAX
from maarco_ros.parameter_table import ParameterSpec, ParameterTable
from maarco_sim.model.params import VEHICLE_PARAMETERS


def _gains(name: str, default: tuple[float, ...], unit: str, description: str) -> ParameterSpec:
    return ParameterSpec(
        name, "double_array", default, unit, description, minimum=0.0, minimum_exclusive=True, length=6
    )


def _positive(name: str, default: float, unit: str, description: str) -> ParameterSpec:
    return ParameterSpec(name, "double", default, unit, description, minimum=0.0, minimum_exclusive=True)


CONTROLLER_NODE_PARAMETERS = ParameterTable(
    "controller_node",
    [
        *VEHICLE_PARAMETERS,
        ParameterSpec(
            "control_rate",
            "double",
            50.0,
            "Hz",
            "control cycles per second of sim time (docs/control.md)",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        _gains("lambda_gain", (1.0,) * 6, "1/s", "diagonal of Lambda, [x, y, z, roll, pitch, yaw] (paper eq. 18)"),
        _gains(
            "k_gain",
            (10.0, 10.0, 10.0, 1.0, 1.0, 1.0),
            "N s/m, N m s/rad",
            "diagonal of K, [x, y, z, roll, pitch, yaw] (paper eq. 18)",
        ),
        ParameterSpec(
            "odom_timeout",
            "double",
            1.0,
            "s",
            "no odometry for this long (wall): stop commanding and warn",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "position_error_warn",
            "double",
            0.1,
            "m",
            "/diagnostics warns when the position error exceeds this",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "max_speed",
            "double",
            0.2,
            "m/s",
            "peak speed of a goal_pose plan; cmd_vel surge and heave are clipped to it",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "max_angular_rate",
            "double",
            0.2,
            "rad/s",
            "peak roll, pitch and yaw rate of a goal_pose plan; cmd_vel yaw rate is clipped to it",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "goal_min_duration",
            "double",
            1.0,
            "s",
            "shortest leg of a goal_pose plan",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "goal_turn_distance",
            "double",
            0.05,
            "m",
            "a goal further than this horizontally is reached by turning to face it, going, and turning "
            "to its heading (sway is not actuated); nearer, in one straight leg",
            minimum=0.0,
        ),
        ParameterSpec(
            "goal_sample_period",
            "double",
            0.1,
            "s",
            "spacing of the poses of the Path a goal_pose plan is published as",
            minimum=0.001,
        ),
        ParameterSpec(
            "input_timeout",
            "double",
            0.5,
            "s",
            "sim time a cmd_vel or cmd_wrench stays in force; then cmd_vel holds its reached pose and "
            "cmd_wrench holds the vehicle where it is",
            minimum=0.0,
            minimum_exclusive=True,
        ),
        ParameterSpec(
            "water_ballast_mass",
            "bool",
            False,
            "",
            "the controller's model carries the water its drums hold (drive_state's ballast_fill, the "
            "mean of the two), in its mass and inertia; false: the paper's trimmed mass (docs/realism.md)",
        ),
        ParameterSpec(
            "sliding_mass",
            "bool",
            False,
            "",
            "the pitch channel: the law's pitch moment realised by the vehicle's sliding mass, its "
            "set-point sent on sliding_mass_cmd with every drive command (sim_node's sliding_mass; "
            "docs/control.md); false: pitch is not actuated, as in the paper",
        ),
        ParameterSpec(
            "land",
            "bool",
            False,
            "",
            "the land law drives the screws' rates on drive_rate_cmd while the simulator's DriveState says "
            "ground or ice (a world; docs/control.md, On the ground); each odometry is answered with the "
            "DriveState of its stamp",
        ),
        ParameterSpec(
            "land_mode",
            "string",
            "auto",
            "",
            "the land law's mode: auto (crab where the path moves sideways to its heading, else steer), "
            "steer (forward and steer) or crab (sideways by co-rotation)",
            choices=("auto", "steer", "crab"),
        ),
        ParameterSpec(
            "land_hold_time",
            "double",
            0.5,
            "s",
            "land: how long the medium must be off the ground before the water law takes back over (a "
            "vehicle touching down bobs on and off the ground)",
            minimum=0.0,
        ),
        ParameterSpec(
            "land_leave_distance",
            "double",
            0.3,
            "m",
            "land: the water law takes back over while the reference is this far off the face the vehicle "
            "is on, away from it (below it under ice, above it on the ground): how a path leaves an ice "
            "sheet's underside or the sea floor",
            minimum=0.0,
        ),
        _positive("screw_lead", 0.1, "m", "land: the screws' advance per revolution p (sim_node's screw_lead)"),
        _positive("land_k_along", 1.0, "1/s", "land: along-track position error to forward speed"),
        _positive("land_k_lateral", 4.0, "1/m^2", "land, steer: lateral error times the path's speed to yaw rate"),
        _positive("land_k_heading", 2.0, "1/s", "land, steer: sin(heading error) to yaw rate"),
        _positive("land_k_crab", 1.0, "1/s", "land, crab: lateral position error to sideways speed"),
        _positive("land_rate_max", 5.0, "rev/s", "land: largest screw rate commanded (sim_node's screw_n_max)"),
        _positive("land_rate_slew", 10.0, "rev/s^2", "land: largest change of a commanded rate per second"),
        _positive("land_estimate_time", 1.0, "s", "land: memory of the ground's measured response (slip, turn)"),
        _positive(
            "land_prior_weight",
            0.5,
            "rev^2/s",
            "land: weight of the no-slip prior in the ground's response (as 1 rev/s driven for 0.5 s)",
        ),
        ParameterSpec(
            "land_turn_min",
            "double",
            0.25,
            "-",
            "land, auto: a turn response measured while steering below this fraction of the blades' "
            "no-slip p/d_hd: the ground rolls the drums instead, and the law crabs (x, y held, the heading "
            "let go) until it next takes over",
            0.0,
            1.0,
        ),
        ParameterSpec(
            "wait_for_reference",
            "bool",
            False,
            "",
            "true: answer no odometry before the first input (a Path, goal_pose, cmd_vel or cmd_wrench); "
            "false: hold station until then",
        ),
        ParameterSpec(
            "wait_for_recorder",
            "bool",
            False,
            "",
            "answer the first odometry once a recorder has matched every output, and the simulator drive_cmd "
            "(the orchestrator's start gate: the bag misses no first message)",
        ),
        RECORDER_WAIT_MAX,
        ParameterSpec(
            "input_schedule",
            "string",
            "",
            "",
            "a CSV file of drive commands (time,T_L,T_R,b_L,b_R; docs/identification.md) played open loop "
            "from the first odometry on, instead of the tracking law; every other input is then ignored. "
            "Empty: off",
        ),
    ],
    VEHICLE_PARAMETERS.presets,
)
"""Every parameter of controller_node."""
