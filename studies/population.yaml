# The population study of issue 15: occupants 50-100 kg x Bell-412 at rotor speed +-5 % x 3 noise
# seeds x every registered controller (702 runs of 10 s at 1 kHz with the 13 controllers registered
# now; the offline bound and the per-step limit dominate: 26 min in one piece on the idle 2-vCPU
# VM, session 8; 68 min for 540 runs under load before; docs/studies.md).
#   mreseat sweep studies/population.yaml --out out/population --report
schema: mreseat-study
schema_version: 1
name: population
description: occupant mass (Table 2.1 scaled) x rotor speed x noise seed x all controllers
sampling: grid
fixed:
  excitation: bell412-noise
  duration_s: 10.0
axes:
  occupant_mass_kg: [50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
  rotor_speed_scale: [0.95, 1.0, 1.05]
  seed: [0, 1, 2]
  controller: all
report:
  heatmap: [occupant_mass_kg, rotor_speed_scale]
