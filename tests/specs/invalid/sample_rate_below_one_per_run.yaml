# expect-field: sample_rate
# 0.5 Hz over 1 s: the second sample was at t = 2 s, past the run's end (issue 27, B5).
name: bad-rate-below-run
study: quarter-car
duration: 1
sample_rate: 0.5   # <-- error: at least 1/duration
configurations:
  A: { inerter: none }
