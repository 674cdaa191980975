# MAARCO under sea ice (issue #26): drums empty, upside down against the sheet's underside, it
# crawls on its screws as on the ground (the land law with its prior mirrored, docs/control.md).
name: under-ice
description: upside down against the underside of a sheet of sea ice, drums empty; settles, 3 m along the underside, 1 m back (30 s)
preset: realistic
world: worlds/sea_ice.yaml
initial:
  pose: [0, 0, 1.476, 3.141592653589793, 0, 0]
  fill: [0, 0]
parameters:
  sim_node: {drive_mount_z: -0.05}
  controller_node: {drive_mount_z: -0.05}
waypoints:
  - {time: 3, pose: [0, 0, 1.476, 0]}
  - {time: 20, pose: [3, 0, 1.476, 0]}
  - {time: 22, pose: [3, 0, 1.476, 0]}
  - {time: 28, pose: [2, 0, 1.476, 0]}
  - {time: 30, pose: [2, 0, 1.476, 0]}
