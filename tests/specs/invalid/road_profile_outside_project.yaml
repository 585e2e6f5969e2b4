# A measured profile named outside the project.
# expect-field: file
name: bad-road-profile-outside
study: quarter-car
road: { speed: 10, profile: { file: ../../outside.csv } }  # <-- error
duration: 1.0
configurations:
  Without inerter: { inerter: none }
