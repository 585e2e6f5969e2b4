# expect-field: speed
name: bad-road-negative_speed
study: quarter-car
road: { speed: -10, bump: { height: 0.05, length: 2 } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
