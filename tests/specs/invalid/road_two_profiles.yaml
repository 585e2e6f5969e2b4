# expect-field: road
name: bad-road-two_profiles
study: quarter-car
road: { speed: 20, step: { height: 0.1 }, sine: { amplitude: 0.01, frequency: 2 } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
