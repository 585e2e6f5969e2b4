# expect-field: syntax
name: bad-syntax
title: An unclosed flow mapping
study: inertance-sweep
flywheel: table2
omega: { from: 0, to: 10, step: 1   # <-- error
vary:
  density: [1240, 2700
