# The tracking controller's view of one control cycle.
# header.stamp: stamp of the odometry the cycle answered. header.frame_id: odom.
# 6-vectors are ordered [x, y, z, roll, pitch, yaw] (pose, world frame odom, ZYX Euler) or
# [X, Y, Z, K, M, N] (body wrench, base_link, forces in N, moments in N m).

std_msgs/Header header

# Desired pose eta_d and its rate at this time: [m, m, m, rad, rad, rad] and per second.
float64[6] desired_pose
float64[6] desired_velocity

# Tracking error e = eta - eta_d (roll and yaw wrapped to (-pi, pi]). [m, rad]
float64[6] pose_error
# Position error norm |p - p_d| [m] and wrapped heading error psi - psi_d [rad].
float64 position_error_norm
float64 heading_error

# Composite error S = e_dot + Lambda e. [m/s, rad/s]
float64[6] composite_error

# Body wrench the control law asks for. [N, N m]
float64[6] commanded_wrench
# Body wrench the clipped drive commands realise: B(eta) u. [N, N m]
float64[6] realised_wrench
# commanded - realised: sway and pitch (not actuated) plus whatever saturation clipped. [N, N m]
float64[6] unrealised_wrench

# Drive commands sent, before the simulator's own limits: [T_L, T_R, b_L, b_R]. [N]
float64[4] drive_command

# Saturation flags of [T_L, T_R, b_L, b_R]: the allocation asked for more than the limit.
bool[4] saturated
# True when |cos(pitch) cos(roll)| < 0.1 and the damped least-squares allocation was used.
bool allocation_singular

# True once the first input (a valid Path, goal, cmd_vel or cmd_wrench) has been received; false
# while holding the start pose.
bool has_reference
# Time since the start of the current reference (negative before it starts). [s]
float64 reference_time

# What the controller follows: one of the MODE_ constants.
uint8 MODE_HOLD = 0      # station keeping: before any input, or after a cmd_wrench timed out
uint8 MODE_PATH = 1      # a Path received on reference
uint8 MODE_GOAL = 2      # the minimum-jerk plan to a goal_pose (also published on reference)
uint8 MODE_VELOCITY = 3  # cmd_vel (holding the reached pose once it times out)
uint8 MODE_WRENCH = 4    # cmd_wrench, allocated only (the tracking law is bypassed)
uint8 MODE_OPEN_LOOP = 5 # an input schedule played as it is (no feedback; errors are zero)
uint8 mode

# The pitch channel (controller_node's sliding_mass): the sliding mass's set-point sent on
# sliding_mass_cmd [m], and whether the law's pitch moment asked for more than its travel gives.
float64 sliding_mass_command
bool sliding_mass_saturated

# On the ground the land law drives the screws' rates (DriveRateCommand) instead of the thrusts
# (docs/control.md, On the ground); it takes over by the medium the simulator reports.
uint8 LAND_MODE_OFF=0    # the tracking law above drives the thrusts (in the water)
uint8 LAND_MODE_STEER=1  # forward and steer: heading, and the lateral error through it
uint8 LAND_MODE_CRAB=2   # crab: sideways by co-rotation, the heading not held
uint8 land_mode
# The medium of the DriveState this cycle answered (DriveState.MEDIUM_*).
uint8 medium
# The screws' rates sent on drive_rate_cmd while the land law drives, else 0. [rev/s]
float64[2] rate_command
# What the land law has measured of the ground: the forward slip s = 1 - a/p [-], and what a rate
# difference does, (g_v [m/rev] sideways, g_r [rad/rev] yaw).
float64 slip_estimate
float64[2] difference_response
