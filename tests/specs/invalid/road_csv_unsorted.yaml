# expect-field: file
name: bad-road-csv_unsorted
study: quarter-car
road: { speed: 10, profile: { file: tests/specs/roads/unsorted.csv } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
