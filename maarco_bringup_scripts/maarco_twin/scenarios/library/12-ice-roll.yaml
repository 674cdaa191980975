# MAARCO on bare ice (issue #26): sideways by co-rotation, where a wheel could not go, then
# straight ahead, where the blades barely bite and slip as the screws speed up (docs/control.md).
name: ice-roll
description: on level bare ice, the drives under the console; settles, 1 m sideways by co-rotation (crab), then 2 m straight ahead (steer), slipping as it speeds up (30 s)
preset: realistic
world: worlds/lake_ice.yaml
initial:
  pose: [0, 0, 4.0665, 0, 0, 0]
  fill: [0, 0]
parameters:
  sim_node: {drive_mount_z: -0.05}
  controller_node: {drive_mount_z: -0.05}
waypoints:
  - {time: 3, pose: [0, 0, 4.0665, 0]}
  - {time: 18, pose: [0, 1, 4.0665, 0]}
  - {time: 20, pose: [0, 1, 4.0665, 0]}
  - {time: 28, pose: [2, 1, 4.0665, 0]}
  - {time: 30, pose: [2, 1, 4.0665, 0]}
