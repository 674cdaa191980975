# The paper's yaw test: a quarter turn to port, then a hold.
name: yaw
description: 20 s turn to yaw = +pi/2, hold 5 s
waypoints:
  - {time: 20, pose: [0, 0, 0, pi/2]}
  - {time: 25, pose: [0, 0, 0, pi/2]}
