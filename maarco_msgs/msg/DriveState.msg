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
