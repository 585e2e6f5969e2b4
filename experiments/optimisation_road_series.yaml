name: optimisation-road-series
title: "Pareto front on an ISO 8608 class C road at 20 m/s: a damper in series with an inerter (b, c)"
report: optimisation-road
study: optimisation
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
configuration:
  strut:
    parallel:
      - { spring: 22000 }
      - series: [ { damper: 1500, name: c }, { inerter: 100, name: b } ]
variables:
  strut.b: [5, 1000]           # kg
  strut.c: [200, 8000]         # N s/m
objectives: [ minimise random.body_acceleration.weighted_rms, minimise random.dynamic_tire_load.rms ]
constraints: [ random.suspension_travel.rms <= 0.02 ]   # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
