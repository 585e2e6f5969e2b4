name: roads-iso
title: The paper's three configurations on ISO 8608 random roads A to E at 10, 20 and 30 m/s
report: roads
study: quarter-car
note: >-
  Each road is one seeded ISO 8608 profile (seed 1) of the class's mean roughness, 40 s long
  at each speed; the first 10 s (fade-in and start-up transient) are left out of every metric.
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 40.0                     # s
sample_rate: 1000                  # Hz
solver: { rtol: 1.0e-7, atol: 1.0e-10 }
metrics: { window: [10, 40] }      # s
configurations:
  Without inerter: { inerter: none }
  Passive inerter: { inerter: { passive: { inertance: 6 } } }
  Variable inerter: { inerter: { variable: { flywheel: table4 } } }
vary:
  road.iso8608.roughness: { A: 1.6e-5, B: 6.4e-5, C: 2.56e-4, D: 1.024e-3, E: 4.096e-3 }   # m^3
  road.speed: [10, 20, 30]         # m/s
figures:
  - { x: road.speed, y: [body_acceleration.weighted_rms, dynamic_tire_load.rms_ratio] }
  - { x: road.iso8608.roughness, y: [body_acceleration.weighted_rms, suspension_travel.rms] }
