name: roads-sweep
title: The paper's three configurations on a 5 mm sine sweep from 0.5 to 20 Hz
report: roads
study: quarter-car
note: >-
  The frequency rises exponentially from 0.5 Hz at t = 0 to 20 Hz at 60 s, so time reads as
  frequency: f(t) = 0.5 x 40^(t / 60) Hz.
vehicle: table3
road: { sweep: { amplitude: 0.005, from: 0.5, to: 20, law: log } }
duration: 60.0                     # s
sample_rate: 1000                  # Hz
solver: { rtol: 1.0e-8, atol: 1.0e-11 }
configurations:
  Without inerter: { inerter: none }
  Passive inerter: { inerter: { passive: { inertance: 6 } } }
  Variable inerter: { inerter: { variable: { flywheel: table4 } } }
