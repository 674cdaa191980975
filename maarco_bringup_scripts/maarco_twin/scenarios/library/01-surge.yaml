# The paper's surge test: 20 s forward to x = 2 m, then a hold.
name: surge
description: 20 s forward to x = 2 m, hold 5 s
waypoints:
  - {time: 20, pose: [2, 0, 0, 0]}
  - {time: 25, pose: [2, 0, 0, 0]}
