# Characterising an inerter from test-rig records (issue 31): three candidate models fitted
# to the same three sine tests and compared. The records are from the virtual rig, not a
# real one: written by
#   inerterlab rig --device '{parallel: [{inerter: 300}, {damper: 150}, {spring: 2000}, {coulomb: {force: 20, smoothing: 0.001}}]}' \
#     --frequency 1,3,6 --amplitude 0.005 --duration 2 --sample-rate 1000 --noise 2 --seed 1 --output experiments/rig
# so the truth is known: b = 300 kg, c = 150 N s/m, k = 2000 N/m, Fc = 20 N, 2 N of load-cell noise.
name: rig-identification
title: Identifying an inerter from virtual test-rig records
study: identification
note: >-
  The records are virtual-rig records, not measurements: written by `inerterlab rig --device
  '{parallel: [{inerter: 300}, {damper: 150}, {spring: 2000}, {coulomb: {force: 20, smoothing: 0.001}}]}'
  --frequency 1,3,6 --amplitude 0.005 --duration 2 --sample-rate 1000 --noise 2 --seed 1
  --output experiments/rig` (an inerter of 300 kg with 150 N s/m of parasitic damping, 2000 N/m
  of stiffness and 20 N of Coulomb friction, 2 N of force noise). Displacement and force only:
  velocity and acceleration are derived from the displacement.
data: [rig/rig-1hz.csv, rig/rig-3hz.csv, rig/rig-6hz.csv]
# The device the rig made the records with (as `--device` took it): the report shows its
# values and its apparent inertance and damping beside the fitted ones, as the rig's truth.
truth: {parallel: [{inerter: 300}, {damper: 150}, {spring: 2000}, {coulomb: {force: 20, smoothing: 0.001}}]}
models:
  Inerter, damper, spring and friction:
    parallel:
      - { inerter: { fit: { initial: 100, bounds: [0, 1000] } }, name: b }
      - { damper: fit, name: c }
      - { spring: fit, name: k }
      - { coulomb: { force: fit, smoothing: 0.001 }, name: fc }
  Inerter, damper and spring:
    parallel:
      - { inerter: fit, name: b }
      - { damper: fit, name: c }
      - { spring: fit, name: k }
  Inerter alone:
    inerter: fit
    name: b
