# expect-field: solver.rtol
# An rtol of 1e300 accepts any step: the run printed an RMS of 1.95e13 m/s^2 (issue 27, B3).
name: bad-loose-rtol
study: quarter-car
duration: 1
sample_rate: 100
solver: { rtol: 1e300, atol: 1e-12 }   # <-- error: rtol must be in (0, 1e-3]
configurations:
  V: { inerter: { variable: { flywheel: table4 } } }
