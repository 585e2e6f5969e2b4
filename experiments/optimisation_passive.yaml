name: optimisation-passive
title: "Pareto front: a passive parallel inerter and damper (b, c) on the paper's step"
report: optimisation
study: optimisation
note: >
  A parallel inerter helps little on this step: at the same tyre load the front matches damping
  alone to within a few tenths of a per cent, and the inertance along it falls towards 0. Its box
  holds damping alone (b = 0), so where the damping-only study's designs dominate members of this
  front, the report says so as a search shortfall, not as a finding.
vehicle: table3
road: { step: { height: 0.1 } }       # m
duration: 3.0                          # s: the step's transient is over by then
sample_rate: 500                       # Hz
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 20]           # kg
  vehicle.suspension_damping: [500, 4000]      # N s/m
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.peak <= 0.12 ]  # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
