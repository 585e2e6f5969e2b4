# expect-field: duration
name: bad-nan
title: NaN duration
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: .nan   # <-- error
sample_rate: 1000
configurations:
  Without inerter: { inerter: none }
