# expect-field: step
name: bad-sensitivity-step
study: sensitivity
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
inputs: [vehicle.sprung_mass]
step: 0.9   # <-- error: at most 0.5
