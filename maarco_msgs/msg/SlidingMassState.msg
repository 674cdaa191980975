# The pitch actuator as the simulator moves it, every step while sim_node's sliding_mass is on.
# header.frame_id: base_link.

std_msgs/Header header

# The mass's position along body +x from the console's centre [m], and its velocity [m/s].
float64 position
float64 velocity

# The set-point the servo holds, clipped to +-x_s_max [m]; saturated: the last command was clipped.
float64 command
bool saturated

# Commands rejected so far (not finite).
uint32 rejected_commands
