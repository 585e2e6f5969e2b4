# expect-field: sample_rate
name: bad-zero-rate
title: Zero sample rate
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 5.0
sample_rate: 0   # <-- error
configurations:
  Without inerter: { inerter: none }
