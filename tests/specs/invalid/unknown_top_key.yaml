# expect-field: durration
name: bad-unknown-top
title: A misspelt key
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
durration: 5.0   # <-- error
sample_rate: 1000
configurations:
  Without inerter: { inerter: none }
