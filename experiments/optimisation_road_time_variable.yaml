name: optimisation-road-time-variable
title: "Pareto front on a simulated ISO 8608 class C road at 20 m/s: the variable inerter (flywheel and damping)"
report: optimisation-road
study: optimisation
note: >
  The variable inerter's flywheel (density, pitch, slider spring, slot count) and the damping,
  on the same simulated road as the two studies before. No `flywheel buildable` constraint
  here: at the paper's slider stop (Eq 8) only a plain disc is buildable (see the optimisation
  report), and a plain disc is a passive inerter, which the study before already covers. So
  this front is what the paper's equations allow, slotted designs included.
  On this record it does about as well as the passive inerter: at the middle of the common
  tyre-load range both are about 2 % below damping alone, and each front has members the
  other study's designs dominate (the report lists them).
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 10.0                        # s
sample_rate: 500                      # Hz
configuration: { inerter: { variable: { flywheel: table4 } } }
variables:
  inerter.variable.flywheel.density: [1000, 8000]          # kg/m^3
  inerter.variable.flywheel.pitch: [0.01, 0.1]             # m/rev
  inerter.variable.flywheel.spring_constant: [200, 5000]   # N/m
  inerter.variable.flywheel.slot_count: [0, 6]             # whole numbers
  vehicle.suspension_damping: [200, 8000]                  # N s/m
objectives: [ minimise body_acceleration.weighted_rms, minimise dynamic_tire_load.rms ]
constraints: [ suspension_travel.rms <= 0.02 ]   # m
algorithm: { nsga2: { seed: 1 } }   # population and generations sized from the variables; stops when the front stops growing
