# expect-field: Passive inerter
name: bad-duplicate-config
title: One configuration name twice
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1.0
sample_rate: 1000
configurations:
  Passive inerter: { inerter: { passive: { inertance: 6 } } }
  Passive inerter: { inerter: { passive: { inertance: 8 } } }   # <-- error
