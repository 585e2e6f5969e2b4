# expect-field: metrics.window
# No sample of a 100 Hz run lies in [0.501, 0.509] s: every metric came out 0 (issue 27, B4).
name: bad-window-no-sample
study: quarter-car
sample_rate: 100
duration: 1
metrics: { window: [0.501, 0.509] }   # <-- error: holds 0 samples
configurations:
  A: { inerter: none }
