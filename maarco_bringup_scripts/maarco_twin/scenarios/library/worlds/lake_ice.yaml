# Bare, level lake ice (the built-in rigid `ice`, docs/terrain.md), the water 2 m below its top
# (sim_node's surface_z, 2 m): ice-roll's world.
ground:
  plane: {z0: 4}
  material: ice
