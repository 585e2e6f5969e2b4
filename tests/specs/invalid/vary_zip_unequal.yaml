# expect-field: vary.vehicle.sprung_mass
name: zipped
study: quarter-car
zip: true
vary:
  vehicle.suspension_damping: [1000, 1500, 2000]
  vehicle.sprung_mass: [300, 350]
configurations:
  Without inerter: { inerter: none }
