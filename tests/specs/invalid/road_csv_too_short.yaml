# expect-field: file
name: bad-road-csv_too_short
study: quarter-car
road: { speed: 10, profile: { file: tests/specs/roads/short.csv } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
