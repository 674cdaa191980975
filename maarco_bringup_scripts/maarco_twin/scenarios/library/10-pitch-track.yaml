# The paper's pitch actuator (issue #24): with the sliding mass, pitch is tracked like depth.
name: pitch-track
description: sink 1 m; with the sliding mass, nose down 0.3 rad, nose up 0.3 rad, level again (60 s)
parameters:
  sim_node: {sliding_mass: true}
  controller_node: {sliding_mass: true}
waypoints:
  - {time: 15, pose: [0, 0, -1, 0]}
  - {time: 17, pose: [0, 0, -1, 0]}
  - {time: 27, pose: [0, 0, -1, 0], pitch: 0.3}
  - {time: 32, pose: [0, 0, -1, 0], pitch: 0.3}
  - {time: 42, pose: [0, 0, -1, 0], pitch: -0.3}
  - {time: 47, pose: [0, 0, -1, 0], pitch: -0.3}
  - {time: 57, pose: [0, 0, -1, 0]}
  - {time: 60, pose: [0, 0, -1, 0]}
