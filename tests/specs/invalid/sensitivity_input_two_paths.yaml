# expect-field: inputs
name: bad-sensitivity-alias
study: sensitivity
duration: 1.0
configurations:
  Strut: { strut: { parallel: [ { spring: 22000 }, { damper: 1500, name: c } ] } }
inputs:
  - strut.c
  - strut.parallel.1.damper   # <-- error: `strut.c` again
