# expect-field: pitch
name: bad-grid-labels
title: Labelled values whose joined labels repeat would name two designs alike
study: inertance-sweep
flywheel: table2
vary:
  density: { "PLA": 1250, "PLA, thin": 1300 }
  pitch: { "thin, wide": 0.02, "wide": 0.03 }   # <-- error: "PLA, thin, wide" twice
omega: { from: 0, to: 10, step: 1 }
