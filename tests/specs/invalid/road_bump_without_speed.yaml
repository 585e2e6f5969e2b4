# expect-field: speed
name: bad-road-bump_without_speed
study: quarter-car
road: { bump: { height: 0.05, length: 2 } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
