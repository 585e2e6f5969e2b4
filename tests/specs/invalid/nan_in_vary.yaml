# expect-field: density
name: bad-nan-vary
title: NaN among the varied values
study: inertance-sweep
flywheel: table2
vary:
  density: [1240, .nan]   # <-- error
omega: { from: 0, to: 10, step: 1 }
