# expect-field: omega
name: bad-sweep-size
title: A thousand designs at ten million speeds each
study: inertance-sweep
flywheel: table2
vary:
  density: { from: 1000, to: 2000, step: 1 }
omega: { from: 0, to: 10, step: 0.000001 }   # <-- error
