# The population grid of population.yaml for the laws of the latest round: passive 0 A,
# clipped-optimal (now following the rotor speed) and shock-guard, 162 runs of 10 s at 1 kHz.
# The full study (every controller, with the bound and the limit) is population.yaml; its
# clipped-optimal rows predate the rotor-speed tracking (docs/studies.md).
#   mreseat sweep studies/population_guard.yaml --out out/population_guard --workers 2
schema: mreseat-study
schema_version: 1
name: population-guard
description: occupant mass (Table 2.1 scaled) x rotor speed x noise seed x passive, clipped-optimal, shock-guard
sampling: grid
fixed:
  excitation: bell412-noise
  duration_s: 10.0
axes:
  occupant_mass_kg: [50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
  rotor_speed_scale: [0.95, 1.0, 1.05]
  seed: [0, 1, 2]
  controller: [passive, clipped-optimal, shock-guard]
report:
  heatmap: [occupant_mass_kg, rotor_speed_scale]
