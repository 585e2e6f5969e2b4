# expect-field: density
name: bad-negative-density
title: Negative density
study: inertance-sweep
flywheel:
  preset: table2
  density: -2700   # <-- error
omega: { from: 0, to: 10, step: 1 }
