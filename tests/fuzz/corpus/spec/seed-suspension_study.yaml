name: suspension-study
title: Effect of each flywheel design parameter on suspension performance (Table 4 flywheel)
report: paper
study: suspension-study
vehicle: table3
road: { step: { height: 0.1 } }
duration: 5.0
sample_rate: 1000
solver: { rtol: 1.0e-9, atol: 1.0e-12 }
flywheel: table4
note: >
  The paper says it studied each parameter's effect on suspension performance but shows none
  of it. Each parameter is varied alone around Table 4, the others held at Table 4's values.
parameters:
  density: { from: 1000, to: 8000, step: 500 }          # kg/m^3
  slot_length: { from: 0.02, to: 0.05, step: 0.0025 }   # m
  thickness: { from: 0.02, to: 0.04, step: 0.0025 }     # m
  pitch: { from: 0.02, to: 0.1, step: 0.005 }           # m/rev
  spring_constant: { from: 200, to: 3000, step: 200 }   # N/m
