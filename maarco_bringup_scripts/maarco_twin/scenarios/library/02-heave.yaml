# The paper's heave test: 20 s up 1 m, then a hold.
name: heave
description: 20 s up to z = +1 m, hold 5 s
waypoints:
  - {time: 20, pose: [0, 0, 1, 0]}
  - {time: 25, pose: [0, 0, 1, 0]}
