# expect-field: pitch
name: bad-grid
title: A vary grid of a billion designs (it must be refused before it is planned)
study: inertance-sweep
flywheel: table2
vary:
  density: { from: 1000, to: 2000, step: 0.1 }
  pitch: { from: 0.04, to: 0.06, step: 0.0001 }   # <-- error
omega: { from: 0, to: 10, step: 1 }
