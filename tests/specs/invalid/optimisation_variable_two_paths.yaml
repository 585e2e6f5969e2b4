# expect-field: strut.parallel.0.spring
name: bad-variables-alias
study: optimisation
duration: 1.0
configuration: { strut: { parallel: [ { spring: 22000, name: k }, { damper: 1500 } ] } }
variables:
  strut.k: [10000, 40000]
  strut.parallel.0.spring: [10000, 40000]   # <-- error: `strut.k` again
objectives: [minimise body_acceleration.rms, minimise dynamic_tire_load.rms]
