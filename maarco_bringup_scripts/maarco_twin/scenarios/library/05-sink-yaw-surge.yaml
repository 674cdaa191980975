# The paper's combined test 2: down, turn to -45 degrees, and 2 m along the new heading.
name: sink-yaw-surge
description: sink 1 m, turn to yaw = -pi/4, surge 2 m along the new heading (57 s)
waypoints:
  - {time: 15, pose: [0, 0, -1, 0]}
  - {time: 17, pose: [0, 0, -1, 0]}
  - {time: 32, pose: [0, 0, -1, -pi/4]}
  - {time: 34, pose: [0, 0, -1, -pi/4]}
  - {time: 54, pose: [1.4142135623730951, -1.414213562373095, -1, -pi/4]}  # 2 m at -45 degrees
  - {time: 57, pose: [1.4142135623730951, -1.414213562373095, -1, -pi/4]}
