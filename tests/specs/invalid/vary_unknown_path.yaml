# expect-field: vary.vehicle.suspension_dampng
name: typo
study: quarter-car
vary:
  vehicle.suspension_dampng: [1000, 2000]
configurations:
  Without inerter: { inerter: none }
