# expect-field: height
name: bad-road
title: A 5 m kerb
study: quarter-car
vehicle: table3
road: { step: { height: 5 } }   # <-- error
duration: 1.0
sample_rate: 1000
configurations:
  Without inerter: { inerter: none }
