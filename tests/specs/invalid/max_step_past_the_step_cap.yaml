# expect-field: solver.max_step
name: bad-max-step
study: quarter-car
duration: 2
sample_rate: 100
solver: { max_step: 1e-7 }   # <-- error: 2e7 steps at the least, over the solver cap
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
