name: passive-inertance-sweep
title: A passive inerter from 0 to 20 kg at three suspension dampings
study: quarter-car
vehicle: table3
vary:
  inerter.passive.inertance: { from: 0, to: 20, step: 2 }   # kg
  vehicle.suspension_damping: [1000, 1500, 2000]             # N s/m
configurations:
  Passive: { inerter: { passive: { inertance: 6 } } }
figures:
  - { x: inerter.passive.inertance, y: [body_acceleration.rms, dynamic_tire_load.rms, suspension_travel.peak] }
