# What the simulator actually applies to the vehicle after limits (and any actuator lag).
# header.stamp: simulation time of the step. header.frame_id: base_link.

std_msgs/Header header

# Applied thrust along body +x at each drive centre. [N]
float64 thrust_left
float64 thrust_right

# Applied net ballast buoyancy of each drive, along world +z, positive = lighter. [N]
float64 ballast_left
float64 ballast_right

# True where the last command for that actuator was outside its limit and was clipped.
bool thrust_left_saturated
bool thrust_right_saturated
bool ballast_left_saturated
bool ballast_right_saturated

# True while no valid command arrived for cmd_timeout: thrust is forced to zero, ballast held.
bool command_timed_out

# Commands rejected since start because a value was not finite (NaN or infinite).
uint32 rejected_commands

# Faults injected into each drive, [left, right] (sim_node's `faults` topic; the controller is not told).
# Factor on the thrust the drive gives [-]: 1 healthy, 0 no thrust.
float64[2] thrust_efficiency
# The screw does not turn: no thrust.
bool[2] drive_stopped
# The ballast fill is frozen: the ballast force stays where it was when the fault came.
bool[2] ballast_stuck
# Water leaking into the drum [m^3/s]: the ballast force falls by rho g times this per second. 0 = none.
float64[2] ballast_leak

# Water in each drum, [left, right], 0 empty to 1 full (0.5 neutral): the state with water_ballast,
# else what the ideal ballast force stands for (0.5 - ballast / (2 ballast_max)).
float64[2] ballast_fill

# The screws' rotation rates, [left, right] [rev/s], positive in the sense that gives forward thrust
# (sim_node's screw_drives; 0 with the paper's ideal force drives).
float64[2] rotation_rate
