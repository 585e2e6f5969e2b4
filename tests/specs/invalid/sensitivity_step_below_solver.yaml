# expect-field: step
# At solver.rtol = 1e-9 a step of 1e-15 measures the solver's noise, not a derivative.
name: bad-sensitivity-noise-step
study: sensitivity
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
inputs: [vehicle.sprung_mass]
step: 1e-15   # <-- error: below 1e4 x rtol
