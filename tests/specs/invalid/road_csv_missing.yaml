# expect-field: file
name: bad-road-csv_missing
study: quarter-car
road: { speed: 20, profile: { file: tests/specs/roads/missing.csv } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
