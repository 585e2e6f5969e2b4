# expect-field: sample_rate
name: bad-samples
title: A trillion samples
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1000000
sample_rate: 1000000   # <-- error
configurations:
  Without inerter: { inerter: none }
