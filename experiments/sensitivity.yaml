name: sensitivity
title: Which inputs matter? Local sensitivity of the step response, passive and variable inerter
study: sensitivity
note: >-
  Elasticities at the paper's design (Table 3 car, 0.1 m step): each input moved by 1 % either
  way. The two inerters are compared on one scale: how much each design parameter moves comfort
  (RMS body acceleration), road holding (RMS tyre load) and rattle space (peak travel).
vehicle: table3
configurations:
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }
  Variable (Table 4): { inerter: { variable: { flywheel: table4 } } }
inputs:
  - vehicle.sprung_mass
  - vehicle.unsprung_mass
  - vehicle.suspension_stiffness
  - vehicle.suspension_damping
  - vehicle.tire_stiffness
  - inerter.passive.inertance
  - inerter.variable.flywheel.density
  - inerter.variable.flywheel.thickness
  - inerter.variable.flywheel.pitch
  - inerter.variable.flywheel.spring_constant
  - inerter.variable.flywheel.slot_offset
outputs: [body_acceleration.rms, dynamic_tire_load.rms, suspension_travel.peak]
