# Faults to inject into the simulated drives, [left, right]: sent on sim_node's `faults` topic
# (reliable + transient-local), each message replaces the whole set; all healthy clears them.
# DriveState reports the active set, /diagnostics shows each faulty drive as ERROR.
# header.stamp: when it was sent (not used: a fault acts from the step after it arrives).

std_msgs/Header header

# Factor on the thrust each drive gives, in [0, 1]: 1 healthy (the default).
float64[2] thrust_efficiency [1.0, 1.0]
# The screw does not turn: no thrust.
bool[2] drive_stopped
# The ballast fill is frozen where it is.
bool[2] ballast_stuck
# Water leaking into the drum [m^3/s], >= 0: the ballast force falls by rho g times this per second.
float64[2] ballast_leak
