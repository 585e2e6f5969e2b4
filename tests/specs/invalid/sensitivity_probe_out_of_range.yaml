# expect-field: inputs
name: bad-sensitivity-probe
study: sensitivity
duration: 9950
sample_rate: 1
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
inputs: [duration]   # <-- error: x 1.01 is past the longest run, 10000 s
