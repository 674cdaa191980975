# Per-drive rotation-rate command of the two helical drives (HD), as a motor controller takes
# them (docs/terrain.md): what a land mission drives with. The simulator takes this or a
# DriveCommand, the newest winning. header.stamp: the stamp of the odometry this command answers
# (the simulator's lockstep mode relies on it). header.frame_id: base_link.

std_msgs/Header header

# Each screw's rotation rate, positive in the sense that drives forward (on the ground as in the
# water), within +-screw_n_max (the simulator clips it and says so in DriveState). [rev/s]
float64 rate_left
float64 rate_right

# Net buoyancy change of each drive's ballast, positive = lighter, as DriveCommand's. [N]
float64 ballast_left
float64 ballast_right
