# expect-field: seed
name: bad-road-fractional_seed
study: quarter-car
road: { speed: 20, iso8608: { class: C, seed: 1.5 } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
