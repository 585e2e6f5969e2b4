# expect-field: model
name: bad-model
title: A variable inerter model that does not exist
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1.0
configurations:
  Variable: { inerter: { variable: { flywheel: table4, model: momentun } } }   # <-- error
