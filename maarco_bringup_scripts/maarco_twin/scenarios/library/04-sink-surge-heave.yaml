# The paper's combined test 1: down, forward, and back up.
name: sink-surge-heave
description: sink 1 m, surge 2 m, rise back to z = 0 (57 s)
waypoints:
  - {time: 15, pose: [0, 0, -1, 0]}
  - {time: 17, pose: [0, 0, -1, 0]}
  - {time: 37, pose: [2, 0, -1, 0]}
  - {time: 39, pose: [2, 0, -1, 0]}
  - {time: 54, pose: [2, 0, 0, 0]}
  - {time: 57, pose: [2, 0, 0, 0]}
