# expect-field: density
name: bad-empty-vary
title: Nothing to vary
study: inertance-sweep
flywheel: table2
vary:
  density: []   # <-- error
omega: { from: 0, to: 10, step: 1 }
