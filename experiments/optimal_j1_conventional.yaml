name: optimal-j1-conventional
title: "Optimal J1 against static stiffness: conventional spring and damper"
report: optimal-j1
study: optimisation
note: >
  After Smith & Wang (2004): at each static stiffness k, the damping (and, in the next studies,
  the inertance) that minimises J1, the RMS body acceleration under a road velocity white noise
  (kappa = 5e-7 m^3/cycle at 25 m/s), on the Table 3 car. Evaluated on the linear model (an H2
  norm from a Lyapunov equation), without time simulation.
vehicle: table3
configuration:
  strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
variables:
  strut.c: [100, 20000]          # N s/m
objectives: [ minimise h2.J1 ]
for_each:
  strut.k: [10000, 20000, 40000, 60000, 80000, 100000, 120000]   # N/m
algorithm: { pattern_search: { tolerance: 0.001, max_iterations: 200 } }
