# expect-field: time_series
name: bad-time-series
study: quarter-car
vary:
  vehicle.suspension_damping: [1000, 2000]
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
time_series: some   # <-- error: `drawn` or `all`
