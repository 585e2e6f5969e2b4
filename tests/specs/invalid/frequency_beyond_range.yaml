# expect-field: frequency.to
name: bad-frequency-range
study: frequency-response
configurations:
  P: { inerter: { passive: { inertance: 5 } } }
frequency: { from: 1, to: 1e308, points: 5 }   # <-- error: the solves overflow
