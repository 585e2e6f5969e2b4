# expect-field: for_each.inerter.variable.flywheel.inner_diameter.1
# Under vary the same value is refused; under for_each its optimum was an arbitrary damping
# shown as "(infeasible)" with no constraint in the study (issue 27, B6).
name: bad-for-each-design
study: optimisation
duration: 1
sample_rate: 100
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  vehicle.suspension_damping: [500, 3000]
for_each:
  inerter.variable.flywheel.inner_diameter: [0.02, 0.2]   # <-- error: 0.2 m is past the outer 0.1 m
objectives: [ minimise body_acceleration.rms ]
algorithm: { global_search: { population: 5, max_generations: 2, starts: 1 } }
