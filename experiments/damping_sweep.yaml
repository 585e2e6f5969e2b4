name: damping-sweep
title: RMS body acceleration and tyre load against suspension damping, with and without an inerter
study: quarter-car
vehicle: table3
vary:
  vehicle.suspension_damping: { from: 500, to: 4000, step: 250 }   # N s/m
configurations:
  Without inerter: { inerter: none }
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
  Variable (Table 4): { inerter: { variable: { flywheel: table4 } } }
