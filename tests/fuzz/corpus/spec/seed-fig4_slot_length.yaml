name: fig4-slot-length
title: Inertance against rotational speed for three slot lengths
report: paper
figure: 4
study: inertance-sweep
flywheel: table2
vary:
  slot_length: [0.045, 0.05, 0.06]   # m
omega: { from: 0, to: 150, step: 0.25 }
