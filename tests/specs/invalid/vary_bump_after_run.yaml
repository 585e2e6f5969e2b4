# One grid point of a varied duration ends before its bump.
# expect-field: duration
name: bad-vary-bump-after-run
study: quarter-car
road: { speed: 10, bump: { height: 0.05, length: 1, start: 1.5 } }
duration: 2.0
vary:
  duration: [2, 1]  # <-- error
configurations:
  Without inerter: { inerter: none }
