name: optimisation-variable
title: "Pareto front: buildable flywheels only (plain discs at the paper's stop) and the damping"
report: optimisation
study: optimisation
note: >
  With `flywheel buildable` this study is decided by the constraint (the report says so above
  the front): at the paper's slider stop (Eq 8) no slotted disc is buildable, so every design on
  the front is a plain disc, a constant inertance, i.e. a passive inerter built as a flywheel. The
  search then drives density to its lower bound (about 1000 kg/m^3) and pitch to its upper
  (0.1 m/rev): the smallest inertance this box allows. That floor, not the flywheel, is why the
  front lies about 1 % above damping alone at the same tyre load; no variable inerter is tested
  here. Its front with slotted designs, as the paper's equations allow them, is in the
  optimisation-road report.
vehicle: table3
road: { step: { height: 0.1 } }       # m
duration: 3.0                          # s
sample_rate: 500                       # Hz
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  inerter.variable.flywheel.density: [1000, 8000]          # kg/m^3
  inerter.variable.flywheel.pitch: [0.01, 0.1]             # m/rev
  inerter.variable.flywheel.spring_constant: [200, 5000]   # N/m
  inerter.variable.flywheel.slot_count: [0, 6]             # whole numbers
  vehicle.suspension_damping: [500, 4000]                  # N s/m
objectives: [ minimise body_acceleration.rms, minimise dynamic_tire_load.rms ]
# `flywheel buildable`: no geometry warning. Table 4 fails it, and so does every slotted disc:
# at the paper's stop (Eq 8, e = L - t/2) a slider's outer half is past its slot's end, so only
# a plain disc (slot_count 0, a constant inertance) is buildable.
constraints: [ suspension_travel.peak <= 0.12, flywheel buildable ]
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
