# Parameters of sim_node (ROS 2 --params-file form). Vehicle keys are those of
# maarco_sim.model.VehicleParams; `preset` (default | paper) is applied first, keys override it.
/**/sim_node:
  ros__parameters:
    preset: default
    time_mode: lockstep          # lockstep | realtime
    control_period: 0.02         # lockstep: sim time advanced per answered command [s]
    integrator_dt: 0.005         # RK4 step [s]
    real_time_factor: 1.0        # realtime: sim seconds per wall second
    publish_rate: 50.0           # realtime: odometry rate in sim time [Hz]
    cmd_timeout: 0.5             # no valid command for this long (sim time): thrust to zero [s]
    lockstep_timeout: 1.0        # lockstep: re-publish odometry after this wall time without a command [s]
    start_time: 1.0              # sim time of the initial state [s] (non-zero: see ROS_NOTES.md)
    initial_pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]   # [x, y, z, roll, pitch, yaw] in odom [m, rad]
    publish_clock: true
    thrust_time_constant: 0.0    # actuator lag [s], 0 = ideal
    ballast_time_constant: 0.0
    thrust_rate_limit: 0.0       # [N/s], 0 = none
    ballast_rate_limit: 0.0
    stop_time: 0.0               # stop stepping at this sim time [s], 0 = never
    wait_for_subscribers: 0      # start once odom has this many subscribers
    paused: false                # hold sim time; settable at run time (ros2 param set ... paused true)
