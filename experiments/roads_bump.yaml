name: roads-bump
title: The paper's three configurations over a 50 mm cosine bump at 5 to 25 m/s
report: roads
report_title: "The paper's three configurations on other roads: a bump, random roads and a sine sweep"
study: quarter-car
note: >-
  The tyre reaches the 1 m long bump at 0.5 s; 5 s covers the body's settling. What it shows:
  the bump is worst at 10-15 m/s, where crossing it takes 0.07-0.1 s, about one wheel-hop period
  (0.09 s); faster, the tyre filters it. From 10 m/s on both inerters lower the peak body
  acceleration (by 2-6 %) and the VDV (by 1-5 %), and raise the tyre-load ratio (passive 6 kg by
  4-12 %, variable by 2-7 %): the bump spins the flywheel to its stop (5.2 kg) from 10 m/s on,
  so there the variable inerter acts as a passive one of 5.2 kg.
vehicle: table3
road: { speed: 10, bump: { height: 0.05, length: 1.0, shape: cosine, start: 0.5 } }
duration: 5.0                      # s
sample_rate: 1000                  # Hz
configurations:
  Without inerter: { inerter: none }
  Passive inerter: { inerter: { passive: { inertance: 6 } } }
  Variable inerter: { inerter: { variable: { flywheel: table4 } } }
vary:
  road.speed: { from: 5, to: 25, step: 5 }   # m/s
figures:
  - { x: road.speed, y: [body_acceleration.peak, body_acceleration.vdv, dynamic_tire_load.rms_ratio, suspension_travel.peak] }
