# expect-field: slot_length
name: short-slot
title: A slot shorter than its slider, with the stop inside the slot
study: inertance-sweep
flywheel:
  preset: table2
  slot_length: 0.03   # <-- error
  slider_stop: slot_end
omega: { from: 0, to: 100, step: 10 }
