# expect-field: vary.solver.rtol.1
name: bad-vary-rtol
study: quarter-car
duration: 1
sample_rate: 100
vary:
  solver.rtol: [1e-9, 0.5]   # <-- error at the second value
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
