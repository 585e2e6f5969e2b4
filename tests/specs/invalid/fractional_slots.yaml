# expect-field: slot_count
name: bad-slots
title: Two and a half slots
study: inertance-sweep
flywheel:
  preset: table2
  slot_count: 2.5   # <-- error
omega: { from: 0, to: 10, step: 1 }
