# Design study of the two springs of the parallel-series seat (Table 4.4: k_s1 1006 N/m,
# k_s2 50000 N/m) under Bell-412 + noise, for passive 0 A and the causal controllers.
#   mreseat sweep studies/springs.yaml --out out/springs --report
schema: mreseat-study
schema_version: 1
name: springs
description: parallel spring k_s1 x series spring k_s2 x controllers, Bell-412 + noise, 10 s
sampling: grid
fixed:
  excitation: bell412-noise
  duration_s: 10.0
axes:
  parallel_stiffness_n_per_m: [500.0, 1006.0, 2000.0, 4000.0, 8000.0]
  series_stiffness_n_per_m: [20000.0, 50000.0, 100000.0, 200000.0]
  controller: [passive, skyhook, stiffness-switching, best-constant]
report:
  heatmap: [parallel_stiffness_n_per_m, series_stiffness_n_per_m]
  controller: best-constant
