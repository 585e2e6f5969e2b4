# expect-field: slot_length
name: bad-slider
title: A slot shorter than half the slider (L < t/2, negative travel in Eq 8)
study: inertance-sweep
flywheel:
  preset: table2
  slot_length: 0.01   # <-- error
omega: { from: 0, to: 10, step: 1 }
