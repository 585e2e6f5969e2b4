# expect-field: rtol
name: bad-rtol
title: A negative solver tolerance
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 0.5
sample_rate: 100
solver: { rtol: -1.0e-6 }   # <-- error
configurations:
  Without inerter: { inerter: none }
