# expect-field: step
# x (1 ± 1e-300) is x itself: the probes would be the base run (empty tables, exit 0).
name: bad-sensitivity-tiny-step
study: sensitivity
solver: { rtol: 1e-305 }
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
inputs: [vehicle.sprung_mass]
step: 1e-300   # <-- error: x (1 + h) == x
