# expect-field: density
name: bad-points
title: A suspension study of a million simulations
study: suspension-study
flywheel: table4
duration: 0.5
sample_rate: 100
parameters:
  density: { from: 1000, to: 2000000, step: 1 }   # <-- error
