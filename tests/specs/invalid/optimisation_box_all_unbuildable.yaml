# expect-field: variables
# Every bound of the box has the inner diameter at or past the outer 0.1 m: nothing to search.
name: bad-box-unbuildable
study: optimisation
duration: 1
sample_rate: 100
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  inerter.variable.flywheel.inner_diameter: [0.12, 0.2]   # <-- error: both bounds at or past the outer diameter
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
algorithm: { nsga2: { population: 8, generations: 2 } }
