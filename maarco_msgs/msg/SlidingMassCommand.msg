# The set-point of the pitch actuator: the mass sliding along body x in the central console
# (sim_node's sliding_mass; docs/realism.md). header.frame_id: base_link.

std_msgs/Header header

# Where the mass should be along body +x (forward) from the console's centre, within
# +-x_s_max (the simulator clips it and says so in SlidingMassState). [m]
float64 position
