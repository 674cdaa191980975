# Open loop, for identification (docs/identification.md): 60 s of random steps and multisines on
# surge, yaw, heave and roll, within the drives' limits, 3 m deep. No controller runs: the vehicle
# drifts where the commands take it. `maarco identify` fits the model's coefficients to such bags.
name: excite
description: open-loop excitation of surge, yaw, heave and roll for 60 s (identification)
initial:
  pose: [0, 0, -3, 0, 0, 0]
inputs:
  excite: {duration: 60, surge: 1.0, yaw: 0.25, heave: 0.6, roll: 0.2, seed: 1}
