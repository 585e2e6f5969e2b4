# The bump's start as a variable whose upper bound is past the run's end: designs that miss
# the bump would win with every metric 0.
# expect-field: start
name: bad-optimisation-bump-start
study: optimisation
road: { speed: 10, bump: { height: 0.05, length: 1, start: 0.5 } }
duration: 2.0
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 100]
  road.bump.start: [0, 10]  # <-- error
objectives: [ minimise body_acceleration.rms ]
algorithm: { pattern_search: {} }
