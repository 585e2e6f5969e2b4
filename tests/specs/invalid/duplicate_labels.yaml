# expect-field: slot_length
name: bad-duplicate
title: The same value twice gives the same label twice
study: inertance-sweep
flywheel: table2
vary:
  slot_length: [0.05, 0.05]   # <-- error
omega: { from: 0, to: 10, step: 1 }
