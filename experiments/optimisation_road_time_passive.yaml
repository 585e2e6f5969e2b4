name: optimisation-road-time-passive
title: "Pareto front on a simulated ISO 8608 class C road at 20 m/s: a passive parallel inerter and damper (b, c)"
report: optimisation-road
study: optimisation
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 10.0                        # s
sample_rate: 500                      # Hz
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 50]        # kg
  vehicle.suspension_damping: [200, 8000]   # N s/m
objectives: [ minimise body_acceleration.weighted_rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.rms <= 0.02 ]   # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
