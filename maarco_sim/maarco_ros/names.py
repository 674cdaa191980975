"""Names of the twin's ROS graph: the namespace the orchestrator runs the nodes in, the topics
(relative to it, as the nodes create them) and the frames (REP-103/105)."""

from __future__ import annotations

NAMESPACE = "/maarco"

# Topics, relative: under the orchestrator they are /maarco/<name>.
ODOM = "odom"  # nav_msgs/Odometry, sim
DRIVE_STATE = "drive_state"  # maarco_msgs/DriveState, sim
DRIVE_CMD = "drive_cmd"  # maarco_msgs/DriveCommand, controller
DRIVE_RATE_CMD = "drive_rate_cmd"  # maarco_msgs/DriveRateCommand: the screws' rates (a land controller's)
TRACKING = "tracking"  # maarco_msgs/TrackingStatus, controller
REFERENCE = "reference"  # nav_msgs/Path, latched, from the user, the orchestrator or a goal's plan
GOAL_POSE = "goal_pose"  # geometry_msgs/PoseStamped, world frame: plan a minimum-jerk path to it
CMD_VEL = "cmd_vel"  # geometry_msgs/Twist, body FLU: surge, heave and yaw rate to follow
WATER_CURRENT = "water_current"  # geometry_msgs/Vector3Stamped, world frame, 10 Hz: the current (realism)
WATER_CURRENT_MEAN = "water_current/mean"  # geometry_msgs/Vector3Stamped, world frame: set the current's mean
FAULTS = "faults"  # maarco_msgs/DriveFaults, latched: drive faults to inject into the simulator
SLIDING_MASS_CMD = "sliding_mass_cmd"  # maarco_msgs/SlidingMassCommand: the pitch actuator's set-point
SLIDING_MASS_STATE = "sliding_mass_state"  # maarco_msgs/SlidingMassState, sim, every step (sliding_mass)
CMD_WRENCH = "cmd_wrench"  # geometry_msgs/WrenchStamped, body: allocated only (your own controller)
IMU = "imu/data"  # sensor_msgs/Imu, frame imu_link
PRESSURE = "pressure"  # sensor_msgs/FluidPressure, absolute [Pa], frame pressure_link
DEPTH = "depth"  # geometry_msgs/PoseWithCovarianceStamped, z only, world frame
DVL = "dvl/twist"  # geometry_msgs/TwistWithCovarianceStamped, frame dvl_link
GPS = "gps/fix"  # sensor_msgs/NavSatFix, frame gps_link (NO_FIX under water)
ALTIMETER = "altimeter"  # sensor_msgs/Range, frame altimeter_link (x along the beam, down): to the ground
ICE_RANGE = "ice_range"  # sensor_msgs/Range, frame ice_range_link (x along the beam, up): to an ice sheet's underside
CLOCK = "/clock"  # rosgraph_msgs/Clock, absolute: sim time is global
MARKERS = "markers"  # visualization_msgs/MarkerArray: the vehicle (sim)
REFERENCE_MARKER = "reference_marker"  # visualization_msgs/MarkerArray, latched: the reference (controller)
ROBOT_DESCRIPTION = "robot_description"  # std_msgs/String, latched: the URDF
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/DiagnosticArray, absolute as diagnostic tools expect
TF = "/tf"  # tf2_msgs/TFMessage, absolute as every ROS tool expects
TF_STATIC = "/tf_static"  # tf2_msgs/TFMessage, latched

# Frames.
WORLD_FRAME = "odom"  # ENU, z up
BODY_FRAME = "base_link"  # FLU, origin at the centre of mass


def absolute(topic: str, namespace: str = NAMESPACE) -> str:
    """The topic's full name under `namespace` (absolute names stay as they are)."""
    return topic if topic.startswith("/") else f"{namespace}/{topic}"
