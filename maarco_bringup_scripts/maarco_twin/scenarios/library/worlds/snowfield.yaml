# A level field of snow (Wong's snow, docs/terrain.md), its top 2 m above the water (sim_node's
# surface_z 0): snow-traverse's world.
ground:
  plane: {z0: 2}
  material: snow
