name: inerter-models-step
title: Three models of the variable inerter on the paper's 0.1 m step
report: inerter-models
study: quarter-car
note: >-
  To be written from the results.
vehicle: table3
road: { step: { height: 0.1 } }    # m
duration: 5.0                      # s
sample_rate: 1000                  # Hz
solver: { rtol: 1.0e-9, atol: 1.0e-12 }
configurations:
  Paper (quasi-static): { inerter: { variable: { flywheel: table4 } } }
  Momentum-consistent: { inerter: { variable: { flywheel: table4, model: momentum } } }
  Slider dynamics: { inerter: { variable: { flywheel: table4, model: slider-dynamics } } }
  Slider dynamics, damped: { inerter: { variable: { flywheel: table4, model: slider-dynamics, slider_damping: 1.7 } } }   # N s/m, damping ratio 0.2
compare:
  - body_acceleration.rms
  - body_acceleration.peak
  - dynamic_tire_load.rms
  - suspension_travel.peak
  - inertance.max
