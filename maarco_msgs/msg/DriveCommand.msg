# Per-drive command of the two helical drives (HD), as the controller asks for it.
# header.stamp: the stamp of the odometry this command answers (the simulator's lockstep mode
# relies on it). header.frame_id: base_link.

std_msgs/Header header

# Thrust of each drive along body +x (forward), acting at the drive centre (0, +-d_hd, 0). [N]
float64 thrust_left
float64 thrust_right

# Net buoyancy change of each drive's ballast, positive = lighter: a force along world +z (up)
# acting at the drive centre. [N]
float64 ballast_left
float64 ballast_right
