name: fig6-pitch
title: Inertance against rotational speed for three ball-screw pitches
report: paper
figure: 6
study: inertance-sweep
flywheel: table2
note: The paper gives no pitch values for Fig 6; these bracket Table 2's 25 mm.
vary:
  pitch: [0.02, 0.025, 0.03]   # m/rev
omega: { from: 0, to: 150, step: 0.25 }
