name: roads-sweep
title: The paper's three configurations on a 5 mm sine sweep from 0.5 to 20 Hz
report: roads
study: quarter-car
note: >-
  The frequency rises exponentially from 0.5 Hz at t = 0 to 20 Hz at 60 s, so time reads as
  frequency: f(t) = 0.5 x 40^(t / 60) Hz. What it shows: the body resonance (about 1.3 Hz, met
  at t = 16 s) and the wheel hop (about 11 Hz, at t = 50 s) as the peaks of the response PSDs,
  where the three configurations part. Over the whole sweep
  the passive 6 kg inerter lowers the weighted body acceleration by 2.3 % and the variable one
  by 1.8 %, raising the tyre-load ratio by 5.5 % and 2.7 %: the same trade as on ISO roads.
vehicle: table3
road: { sweep: { amplitude: 0.005, from: 0.5, to: 20, law: log } }
duration: 60.0                     # s
sample_rate: 1000                  # Hz
solver: { rtol: 1.0e-8, atol: 1.0e-11 }
configurations:
  Without inerter: { inerter: none }
  Passive inerter: { inerter: { passive: { inertance: 6 } } }
  Variable inerter: { inerter: { variable: { flywheel: table4 } } }
