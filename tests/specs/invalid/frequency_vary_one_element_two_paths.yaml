# expect-field: strut.parallel.1.inerter
name: bad-frequency-vary-alias
study: frequency-response
frequency: { from: 0.1, to: 30, points: 50, scale: log }
configurations:
  Parallel inerter:
    strut: { parallel: [ { spring: 22000 }, { inerter: 6, name: b }, { damper: 1500 } ] }
vary:
  strut.b: [5, 20]
  strut.parallel.1.inerter: [50]   # <-- error: `strut.b` again
