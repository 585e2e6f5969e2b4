# expect-field: class
name: bad-road-class_z
study: quarter-car
road: { speed: 20, iso8608: { class: Z, seed: 1 } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
