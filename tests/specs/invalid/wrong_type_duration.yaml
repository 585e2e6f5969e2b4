# expect-field: duration
name: bad-type
title: Duration as words
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: five seconds   # <-- error
sample_rate: 1000
configurations:
  Without inerter: { inerter: none }
