# expect-field: frequency.0
name: bad-frequency-tiny
study: frequency-response
configurations:
  P: { inerter: { passive: { inertance: 5 } } }
frequency: [1e-300, 1e-299]   # <-- error: subnormal gains
