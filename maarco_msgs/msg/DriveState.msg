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

# True where the drive follows a DriveRateCommand's rate rather than a DriveCommand's thrust.
bool[2] rate_commanded

# On the ground (sim_node's world; docs/terrain.md), per drive [left, right]:
# the drum bears on the ground or the ice
bool[2] ground_contact
# the ground's push on the drive [N]
float64[2] ground_load
# the drum's deepest sinkage into it [m]
float64[2] sinkage
# the slip across the blades, load-weighted: 0 the drum goes where its blade says, 1 it spins in
# place (1 - u / (n p) driving straight ahead) [-]
float64[2] slip
# the ground's torque on the drum about its axis: what loads the motor [N m]
float64[2] ground_torque
# the console's belly on the ground (the vehicle ploughs) [N]
float64 belly_load

# Where the vehicle is: the medium a controller switches its mode by.
uint8 MEDIUM_WATER=0      # wholly under water, off the ground
uint8 MEDIUM_SURFACE=1    # floating, partly out of the water
uint8 MEDIUM_GROUND=2     # on the ground (in or out of the water): its screws bear on it
uint8 MEDIUM_ICE=3        # on a rigid ground (ice)
uint8 MEDIUM_UNDER_ICE=4  # against the underside of an ice sheet (a world file's ice: docs/terrain.md)
uint8 MEDIUM_AIR=5        # out of the water and off the ground (falling, or no ground under it)
uint8 medium
