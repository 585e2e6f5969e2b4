name: fig2-inertance
title: Inertance against rotational speed of the variable inertia flywheel (Table 2)
report: paper
figure: 2
study: inertance-sweep
flywheel: table2
omega: { from: 0, to: 150, step: 0.25 }   # rad/s
paper:
  # Section 3, text beside Fig 2.
  min_inertance: 349        # kg, "at any rotational speed below 75 rad/s"
  max_inertance: 383        # kg, "above 80 rad/s"
  rise_start_speed: 75      # rad/s
  rise_end_speed: 80        # rad/s
