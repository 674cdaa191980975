# Parameters of controller_node (ROS 2 --params-file form), defaults of spec/CONTROL.md.
/**/controller_node:
  ros__parameters:
    control_rate: 50.0                             # [Hz]
    lambda_gain: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]    # Lambda diagonal [1/s]
    k_gain: [10.0, 10.0, 10.0, 1.0, 1.0, 1.0]      # K diagonal [N s/m, N m s/rad]
    odom_timeout: 1.0                              # no odometry for this long (wall): stop commanding [s]
    wait_for_reference: false                      # true: answer no odometry before a Path (else hold station)
    preset: default                                # the controller's own model of the plant (vehicle keys as in sim.yaml)
