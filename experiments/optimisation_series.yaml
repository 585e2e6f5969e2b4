name: optimisation-series
title: "Pareto front: a damper in series with an inerter (b, c) beside the spring, on the paper's step"
report: optimisation
study: optimisation
note: >
  A damper in series with an inerter beside the spring is the one layout here that clearly
  improves on damping alone: at the middle of the common tyre-load range its front has about 3 %
  less RMS body acceleration, and it dominates most of the other fronts' designs.
vehicle: table3
road: { step: { height: 0.1 } }       # m
duration: 3.0                          # s
sample_rate: 500                       # Hz
configuration:
  strut:
    parallel:
      - { spring: 22000 }                                        # N/m, Table 3's
      - series: [ { damper: 1500, name: c }, { inerter: 100, name: b } ]
variables:
  strut.b: [5, 1000]           # kg
  strut.c: [500, 8000]         # N s/m
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.peak <= 0.12 ]  # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
