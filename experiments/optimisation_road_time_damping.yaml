name: optimisation-road-time-damping
title: "Pareto front on a simulated ISO 8608 class C road at 20 m/s: damping only"
report: optimisation-road
study: optimisation
note: >
  The road fronts again, now simulated in time on one 10 s realisation of the class C road
  (seed 1) instead of predicted from its spectrum, so that the variable inerter, which is not
  linear, can take part. The three time-domain studies share the road, the record and the
  objectives (the ISO 2631-1 weighted RMS body acceleration and the RMS dynamic tyre load over
  the whole record), so their fronts are compared at the end of the report.
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 10.0                        # s
sample_rate: 500                      # Hz
configuration: { inerter: none }
variables:
  vehicle.suspension_damping: [200, 8000]   # N s/m
objectives: [ minimise body_acceleration.weighted_rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.rms <= 0.02 ]   # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
