name: optimal-j3-series
title: "Optimal J3 against static stiffness: damper in series with an inerter"
report: optimal-h2
study: optimisation
vehicle: table3
configuration:
  strut:
    parallel:
      - { spring: 20000, name: k }
      - series: [ { damper: 1500, name: c }, { inerter: 10, name: b } ]
variables:
  strut.c: [100, 20000]          # N s/m
  strut.b: [0.1, 1000]           # kg
objectives: [ minimise h2.J3 ]
for_each:
  strut.k: [10000, 20000, 40000, 60000, 80000, 100000, 120000]   # N/m
