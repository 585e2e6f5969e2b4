# expect-field: length
name: bad-road-zero_length
study: quarter-car
road: { speed: 20, iso8608: { class: C, seed: 1, length: 0 } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
