# expect-field: tire_stiffness
name: bad-inf
title: Infinite tyre stiffness
study: quarter-car
vehicle:
  preset: table3
  tire_stiffness: .inf   # <-- error
road: { step: { height: 0.1 } }
duration: 5.0
sample_rate: 1000
configurations:
  Without inerter: { inerter: none }
