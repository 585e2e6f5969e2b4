# A road's seed as a design variable: every fractional candidate fails, and a whole one only
# picks the luckiest road.
# expect-field: seed
name: bad-optimisation-seed-variable
study: optimisation
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 2.0
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 100]
  road.iso8608.seed: [1, 7]  # <-- error
objectives: [ minimise body_acceleration.rms ]
algorithm: { pattern_search: {} }
