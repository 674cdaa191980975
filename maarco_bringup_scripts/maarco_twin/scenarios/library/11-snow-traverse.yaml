# MAARCO on land (issue #26): the land law follows a path on snow, steering (docs/control.md).
name: snow-traverse
description: on level snow, the drives under the console; settles, 5 m ahead, a 90 degree turn on the spot, 3 m on (55 s)
preset: realistic
world: worlds/snowfield.yaml
initial:
  pose: [0, 0, 4.0665, 0, 0, 0]
  fill: [0, 0]
parameters:
  sim_node: {drive_mount_z: -0.05}
  controller_node: {drive_mount_z: -0.05}
waypoints:
  - {time: 3, pose: [0, 0, 4.0665, 0]}
  - {time: 28, pose: [5, 0, 4.0665, 0]}
  - {time: 38, pose: [5, 0, 4.0665, pi/2]}
  - {time: 53, pose: [5, 3, 4.0665, pi/2]}
  - {time: 55, pose: [5, 3, 4.0665, pi/2]}
