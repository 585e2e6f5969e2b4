name: fig7-spring
title: Inertance against rotational speed for three spring constants
report: paper
figure: 7
study: inertance-sweep
flywheel: table2
note: The paper gives no spring constants for Fig 7; these bracket Table 2's 1030 N/m.
vary:
  spring_constant: [700, 1030, 1400]   # N/m
omega: { from: 0, to: 150, step: 0.25 }
