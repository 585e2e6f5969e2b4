# expect-field: configurations
name: bad-configurations
title: Configurations as a list, not a labelled map
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
configurations:
  - { inerter: none }   # <-- error
