name: roads-bump
title: The paper's three configurations over a 50 mm cosine bump at 5 to 25 m/s
report: roads
study: quarter-car
note: The tyre reaches the 1 m long bump at 0.5 s; 5 s covers the body's settling.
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
