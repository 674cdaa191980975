# The real vehicle's dive: it starts floating with its drums empty, at its hydrostatic
# equilibrium (the origin 4.1 cm below the surface at z = 2 m: 84 % of its volume under water),
# floods and goes down to 1 m below the surface, 2 m forward, then drains, comes up and floats.
name: dive-and-surface
description: from floating, flood and dive to 1 m depth, 2 m forward, drain and float again (95 s)
preset: realistic
initial:
  pose: [0, 0, 1.9589007380691088, 0, 0, 0]
  fill: [0, 0]
waypoints:
  - {time: 5, pose: [0, 0, 1.9589007380691088, 0]}
  - {time: 30, pose: [0, 0, 1, 0]}
  - {time: 35, pose: [0, 0, 1, 0]}
  - {time: 55, pose: [2, 0, 1, 0]}
  - {time: 60, pose: [2, 0, 1, 0]}
  - {time: 85, pose: [2, 0, 1.9589007380691088, 0]}
  - {time: 95, pose: [2, 0, 1.9589007380691088, 0]}
