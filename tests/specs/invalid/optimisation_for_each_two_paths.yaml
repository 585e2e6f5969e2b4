# expect-field: strut.k
# A `for_each` by name over a variable by position would print identical "optima" at
# different labels: the swept input is the searched one.
name: bad-for-each-alias
study: optimisation
duration: 1.0
configuration: { strut: { parallel: [ { spring: 22000, name: k }, { damper: 1500 } ] } }
variables:
  strut.parallel.0.spring: [10000, 40000]
objectives: [minimise body_acceleration.rms]
for_each:
  strut.k: [15000, 20000, 25000]   # <-- error: also a variable
