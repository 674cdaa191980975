# A level field of snow (Wong's snow, docs/terrain.md), its top 2 m above the water (at
# sim_node's surface_z, 2 m): snow-traverse's world.
ground:
  plane: {z0: 4}
  material: snow
