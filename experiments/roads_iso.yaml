name: roads-iso
title: The paper's three configurations on ISO 8608 random roads A to E at 10, 20 and 30 m/s
report: roads
study: quarter-car
note: >-
  Each road is one seeded ISO 8608 profile (seed 1) of the class's mean roughness, 40 s long
  at each speed; the first 10 s (fade-in and start-up transient) are left out of every metric.
  What it shows: on a real road the variable inerter is mostly a small passive one. Its
  flywheel turns slowly on good roads, so its inertance stays near its lowest, 2.8 kg (up to
  3 kg on A-B roads), and reaches its 5.2 kg stop only on D and E roads. Against no inerter it
  lowers the weighted body acceleration by 1.1-1.3 % (the 6 kg passive one by 1.3-1.4 %) and
  raises the tyre-load ratio by 2.6-3.6 % (the passive one by 5.6-6.1 %), on every class and speed:
  a small comfort gain bought with road holding, as on the paper's step. Comfort falls about one
  ISO 2631-1 band per class (4x the roughness, 2x the RMS: the car is nearly linear). With
  waviness 2 the road seen in time has a PSD proportional to v / f^2, so every RMS grows as
  sqrt(v) and the crest factor does not depend on speed.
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
