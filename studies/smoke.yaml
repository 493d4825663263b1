# The smoke study: what the tests and a newcomer run first (12 runs of 2 s, a few seconds).
#   mreseat sweep studies/smoke.yaml --out out/smoke --report
schema: mreseat-study
schema_version: 1
name: smoke
description: two occupant masses x two rotor speeds x passive 0 A, on-off skyhook, stiffness switching
sampling: grid
fixed:
  excitation: bell412-noise
  duration_s: 2.0
  seed: 0
axes:
  occupant_mass_kg: [50.0, 100.0]
  rotor_speed_scale: [0.95, 1.05]
  controller: [passive, skyhook, stiffness-switching]
report:
  heatmap: [occupant_mass_kg, rotor_speed_scale]
