# expect-field: figures.0.y.1
name: figures
study: quarter-car
vary:
  vehicle.suspension_damping: [1000, 2000]
configurations:
  Without inerter: { inerter: none }
figures:
  - { x: vehicle.suspension_damping, y: [body_acceleration.rms, body_acceleration.mean] }
