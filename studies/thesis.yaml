# The thesis scenarios (what `mreseat compare-thesis --controllers` runs) as a study.
#   mreseat sweep studies/thesis.yaml --out out/thesis --report
schema: mreseat-study
schema_version: 1
name: thesis
description: 'the scenarios of mreseat compare-thesis as a study: the five floor excitations of section
  5.6 (bump 2 s, the others 10 s) x every controller of the comparison'
sampling: list
fixed:
  seed: 0
cases:
- excitation: bell412
  controller: passive
  duration_s: 10.0
- excitation: bell412
  controller: skyhook
  duration_s: 10.0
- excitation: bell412
  controller: psofnn
  duration_s: 10.0
- excitation: bell412
  controller: scheduled
  duration_s: 10.0
- excitation: bell412
  controller: stiffness-switching
  duration_s: 10.0
- excitation: bell412
  controller: best-constant
  duration_s: 10.0
- excitation: bell412
  controller: bound
  duration_s: 10.0
- excitation: noise
  controller: passive
  duration_s: 10.0
- excitation: noise
  controller: skyhook
  duration_s: 10.0
- excitation: noise
  controller: psofnn
  duration_s: 10.0
- excitation: noise
  controller: scheduled
  duration_s: 10.0
- excitation: noise
  controller: stiffness-switching
  duration_s: 10.0
- excitation: noise
  controller: best-constant
  duration_s: 10.0
- excitation: noise
  controller: bound
  duration_s: 10.0
- excitation: bell412-noise
  controller: passive
  duration_s: 10.0
- excitation: bell412-noise
  controller: skyhook
  duration_s: 10.0
- excitation: bell412-noise
  controller: psofnn
  duration_s: 10.0
- excitation: bell412-noise
  controller: scheduled
  duration_s: 10.0
- excitation: bell412-noise
  controller: stiffness-switching
  duration_s: 10.0
- excitation: bell412-noise
  controller: best-constant
  duration_s: 10.0
- excitation: bell412-noise
  controller: bound
  duration_s: 10.0
- excitation: bump
  controller: passive
  duration_s: 2.0
- excitation: bump
  controller: skyhook
  duration_s: 2.0
- excitation: bump
  controller: psofnn
  duration_s: 2.0
- excitation: bump
  controller: scheduled
  duration_s: 2.0
- excitation: bump
  controller: stiffness-switching
  duration_s: 2.0
- excitation: bump
  controller: best-constant
  duration_s: 2.0
- excitation: bump
  controller: bound
  duration_s: 2.0
- excitation: sweep
  controller: passive
  duration_s: 10.0
- excitation: sweep
  controller: skyhook
  duration_s: 10.0
- excitation: sweep
  controller: psofnn
  duration_s: 10.0
- excitation: sweep
  controller: scheduled
  duration_s: 10.0
- excitation: sweep
  controller: stiffness-switching
  duration_s: 10.0
- excitation: sweep
  controller: best-constant
  duration_s: 10.0
- excitation: sweep
  controller: bound
  duration_s: 10.0
