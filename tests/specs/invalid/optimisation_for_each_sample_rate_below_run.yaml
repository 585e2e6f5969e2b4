# expect-field: for_each.sample_rate.0
name: bad-for-each-rate
study: optimisation
duration: 1
sample_rate: 100
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  vehicle.suspension_damping: [500, 3000]
for_each:
  sample_rate: [0.5]   # <-- error
objectives: [ minimise body_acceleration.rms ]
algorithm: { global_search: { population: 5, max_generations: 2, starts: 1 } }
