name: fig5-thickness
title: Inertance against rotational speed for three flywheel thicknesses
report: paper
figure: 5
study: inertance-sweep
flywheel: table2
vary:
  thickness: [0.03, 0.04, 0.05]   # m
omega: { from: 0, to: 150, step: 0.25 }
