name: optimal-j3-conventional
title: "Optimal J3 against static stiffness: conventional spring and damper"
report: optimal-h2
study: optimisation
vehicle: table3
configuration:
  strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
variables:
  strut.c: [100, 20000]          # N s/m
objectives: [ minimise h2.J3 ]
for_each:
  strut.k: [10000, 20000, 40000, 60000, 80000, 100000, 120000]   # N/m
