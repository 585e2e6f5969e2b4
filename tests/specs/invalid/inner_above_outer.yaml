# expect-field: inner_diameter
name: bad-diameters
title: A hole wider than the disc
study: inertance-sweep
flywheel:
  preset: table2
  inner_diameter: 0.2   # <-- error
omega: { from: 0, to: 10, step: 1 }
