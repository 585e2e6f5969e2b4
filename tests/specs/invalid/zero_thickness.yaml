# expect-field: thickness
name: bad-zero
title: A slider of zero thickness
study: inertance-sweep
flywheel:
  preset: table2
  thickness: 0   # <-- error
omega: { from: 0, to: 10, step: 1 }
