# A bump the tyre reaches only after the run ends: a flat road, every metric 0.
# expect-field: start
name: bad-road-bump-after-run
study: quarter-car
road: { speed: 10, bump: { height: 0.05, length: 1, start: 3 } }  # <-- error
duration: 2.0
configurations:
  Without inerter: { inerter: none }
