# sink-yaw-surge with a failing left drive: from t = 30 s it gives half the thrust it is asked for.
# The controller is not told.
name: drive-fault
description: sink-yaw-surge, the left drive at 50 % thrust efficiency from t = 30 s
preset: default
waypoints:
  - {time: 15, pose: [0, 0, -1, 0]}
  - {time: 17, pose: [0, 0, -1, 0]}
  - {time: 32, pose: [0, 0, -1, -pi/4]}
  - {time: 34, pose: [0, 0, -1, -pi/4]}
  - {time: 54, pose: [1.4142135623730951, -1.414213562373095, -1, -pi/4]}
  - {time: 57, pose: [1.4142135623730951, -1.414213562373095, -1, -pi/4]}
faults:
  - {time: 30, drive: left, thrust_efficiency: 0.5}
