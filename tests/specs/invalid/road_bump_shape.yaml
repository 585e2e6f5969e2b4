# expect-field: shape
name: bad-road-bump_shape
study: quarter-car
road: { speed: 20, bump: { height: 0.05, length: 2, shape: square } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
