# expect-field: window
name: bad-window
study: quarter-car
metrics: { window: [3, 1] }
duration: 5.0
configurations:
  Without inerter: { inerter: none }
