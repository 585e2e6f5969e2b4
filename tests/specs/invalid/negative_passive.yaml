# expect-field: inertance
name: bad-passive
title: Negative inertance
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1.0
sample_rate: 1000
configurations:
  Passive inerter: { inerter: { passive: { inertance: -6 } } }   # <-- error
