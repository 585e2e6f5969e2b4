name: optimisation-stiffness
title: "Optimal RMS body acceleration against static stiffness, passive parallel inerter"
report: optimisation
study: optimisation
note: >
  One objective at each static stiffness, by the default global search: the passive
  inertance that minimises RMS body acceleration on the step grows with stiffness and reaches
  the top of its range, 20 kg, from 70 kN/m on (marked "on its bound": a larger inerter would
  do better still); the best damping stays between 1.3 and 1.7 kN s/m up to 30 kN/m and
  rises to 4.9 kN s/m at 120 kN/m.
vehicle: table3
road: { step: { height: 0.1 } }       # m
duration: 3.0                          # s
sample_rate: 500                       # Hz
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 20]           # kg
  vehicle.suspension_damping: [200, 6000]      # N s/m
objectives: [ minimise body_acceleration.rms ]
constraints: [ suspension_travel.peak <= 0.12 ]  # m
for_each:
  vehicle.suspension_stiffness: [10000, 30000, 50000, 70000, 90000, 120000]   # N/m
