name: optimisation-damping
title: "Pareto front: damping only, no inerter"
report: optimisation
report_title: "Optimal suspensions on the paper's step: Pareto fronts of comfort against tyre load, and the best comfort against stiffness"
study: optimisation
vehicle: table3
road: { step: { height: 0.1 } }       # m
duration: 3.0                          # s
sample_rate: 500                       # Hz
configuration: { inerter: none }
variables:
  vehicle.suspension_damping: [500, 4000]      # N s/m
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.peak <= 0.12 ]  # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
