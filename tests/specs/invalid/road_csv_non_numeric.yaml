# expect-field: file
name: bad-road-csv_non_numeric
study: quarter-car
road: { speed: 10, profile: { file: tests/specs/roads/non_numeric.csv } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
