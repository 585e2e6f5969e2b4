# expect-field: spring_constant
name: bad-huge
title: A number past f64
study: inertance-sweep
flywheel:
  preset: table2
  spring_constant: 1e400   # <-- error
omega: { from: 0, to: 10, step: 1 }
