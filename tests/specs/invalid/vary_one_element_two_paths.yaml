# expect-field: strut.parallel.0.spring
# One strut element by its name and by its position is one input: varying both would label
# rows k = 10000 and 20000 that both hold k = 30000's numbers.
name: bad-vary-alias
study: quarter-car
duration: 1.0
configurations:
  Strut: { strut: { parallel: [ { spring: 22000, name: k }, { damper: 1500 } ] } }
vary:
  strut.k: [10000, 20000]
  strut.parallel.0.spring: [30000]   # <-- error: `strut.k` again
