# The smoke study: what the tests and a newcomer run first (24 runs of 2 s, well under a minute).
#   mreseat sweep studies/smoke.yaml --out out/smoke --report
schema: mreseat-study
schema_version: 1
name: smoke
description: three occupants x two rotor speeds x passive, skyhook, stiffness switching, best constant
sampling: grid
fixed:
  excitation: bell412-noise
  duration_s: 2.0
  seed: 0
axes:
  occupant_mass_kg: [50.0, 75.0, 100.0]
  rotor_speed_scale: [0.95, 1.05]
  controller: [passive, skyhook, stiffness-switching, best-constant]
report:
  heatmap: [occupant_mass_kg, rotor_speed_scale]
