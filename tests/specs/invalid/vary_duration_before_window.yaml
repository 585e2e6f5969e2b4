# expect-field: duration
# The window is checked against every varied duration, not only the spec's own: a 1 s run
# measured over [2, 5] would report every metric as 0.
name: bad-window-vary
study: quarter-car
metrics: { window: [2, 5] }
configurations:
  Without inerter: { inerter: none }
vary:
  duration: [1, 5]   # <-- error: the window ends after a 1 s run
