name: optimisation-road-damping
title: "Pareto front on an ISO 8608 class C road at 20 m/s (predicted from its spectrum): damping only"
report: optimisation-road
report_title: "Pareto fronts on an ISO 8608 class C road at 20 m/s: from its spectrum and simulated"
study: optimisation
note: >
  The same comparison on a random road: RMS body acceleration (ISO 2631-1 weighted) against
  RMS dynamic tyre load on an ISO 8608 class C road at 20 m/s, both predicted exactly from the
  road's spectrum on the linear model (random.*), so each candidate costs milliseconds and no
  time simulation. The variable inerter is not linear and has no such prediction; it is
  simulated on this road in the time-domain studies further down (and in the inerter-models
  report).
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
configuration:
  strut: { parallel: [ { spring: 22000 }, { damper: 1500, name: c } ] }
variables:
  strut.c: [200, 8000]         # N s/m
objectives: [ minimise random.body_acceleration.weighted_rms, minimise random.dynamic_tire_load.rms ]
constraints: [ random.suspension_travel.rms <= 0.02 ]   # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
