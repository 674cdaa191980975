# Station keeping 1 m below the surface against a cross current of 0.1 m/s with fluctuation. The
# current is along the world y axis, across the vehicle's heading: sway is not actuated.
name: current-hold
description: hold a pose 1 m deep for 60 s against a 0.1 m/s cross current with fluctuation
preset: realistic
initial:
  pose: [0, 0, 1, 0, 0, 0]
environment:
  current_mean: [0, 0.1, 0]
  current_sigma: [0.02, 0.02, 0]
  current_time_constant: 10
  current_seed: 1
waypoints:
  - {time: 60, pose: [0, 0, 1, 0]}
