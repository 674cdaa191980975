# MAARCO out of a lake (issue #26): afloat, the water law drives it to the beach on thrust; as the
# drums touch the sand the land law takes over from the screws' rates, and climbs (docs/control.md).
name: shore-exit
description: afloat in a lake, the drives under the console, drums empty; 2 m to a 15 % sand beach, grounds, climbs 3 m out onto land (60 s)
preset: realistic
world: worlds/beach.yaml
initial:
  pose: [0, 0, 1.9427185788, 0, 0, 0]  # floating at its equilibrium (drive_mount_z -0.05, drums empty)
  fill: [0, 0]
parameters:
  sim_node: {drive_mount_z: -0.05}
  controller_node: {drive_mount_z: -0.05}
waypoints:
  - {time: 5, pose: [0, 0, 1.9427185788, 0]}
  - {time: 30, pose: [2, 0, 1.9427185788, 0]}
  - {time: 55, pose: [5, 0, 2.36, 0]}
  - {time: 60, pose: [5, 0, 2.36, 0]}
