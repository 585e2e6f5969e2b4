name: fig3-density
title: Inertance against rotational speed for three flywheel materials
report: paper
figure: 3
study: inertance-sweep
flywheel: table2
vary:
  density: { PLA: 1240, Aluminium: 2700, Steel: 8000 }   # kg/m^3
omega: { from: 0, to: 150, step: 0.25 }
paper:
  max_inertance: { PLA: 176, Aluminium: 382, Steel: 1250 }   # kg
