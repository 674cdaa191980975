# A level sheet of sea ice 0.5 m thick floating on sim_node's water (surface_z 2 by default: its
# underside 0.46 m below it in water of 1000 kg/m^3), with a lead 3 m across at x = 6 (docs/terrain.md,
# Ice sheets): under-ice's world.
ice:
  thickness: 0.5
  leads:
    - {centre: [6.0, 0.0], radius: 1.5}
