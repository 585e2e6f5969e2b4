# A fractional seed in `for_each`: every candidate at that value would fail.
# expect-field: seed
name: bad-optimisation-for-each-seed
study: optimisation
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 2.0
configuration: { inerter: { passive: { inertance: 6 } } }
variables:
  inerter.passive.inertance: [0, 100]
for_each:
  road.iso8608.seed: [1, 2.5]  # <-- error
objectives: [ minimise body_acceleration.rms ]
