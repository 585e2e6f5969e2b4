# expect-field: vary.vehicle.suspension_damping.1
name: negative
study: quarter-car
vary:
  vehicle.suspension_damping: [1000, -5]
configurations:
  Without inerter: { inerter: none }
