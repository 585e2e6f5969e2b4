# expect-field: inputs
name: bad-sensitivity-zero
study: sensitivity
configurations:
  Without inertance: { inerter: { passive: { inertance: 0 } } }
inputs: [inerter.passive.inertance]   # <-- error: 0 cannot be moved by a relative step
