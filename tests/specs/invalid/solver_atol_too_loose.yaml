# expect-field: solver.atol
name: bad-loose-atol
study: quarter-car
duration: 1
sample_rate: 100
solver: { atol: 1e300 }   # <-- error: atol must be in (0, 1e-6]
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
