# expect-field: vary.sample_rate.1
# The window holds 2 samples at 100 Hz and none at 10 Hz: refused at the varied rate.
name: bad-vary-window-no-sample
study: quarter-car
duration: 1
metrics: { window: [0.5, 0.51] }
vary:
  sample_rate: [100, 10]   # <-- error at 10 Hz
configurations:
  A: { inerter: none }
