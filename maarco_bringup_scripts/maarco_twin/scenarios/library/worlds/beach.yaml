# A lake's sand beach: dry sand (Wong's, docs/terrain.md) rising 15 % along +x, the shoreline
# (sim_node's surface_z 2 m) at x = 3 m: shore-exit's world.
ground:
  plane: {z0: 1.55, slope: [0.15, 0]}
  material: dry_sand
