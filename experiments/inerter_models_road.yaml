name: inerter-models-road
title: Three models of the variable inerter on an ISO 8608 class C road at 20 m/s
report: inerter-models
study: quarter-car
note: >-
  To be written from the results.
vehicle: table3
road: { speed: 20, iso8608: { class: C, seed: 1 } }
duration: 40.0                     # s
sample_rate: 1000                  # Hz
solver: { rtol: 1.0e-7, atol: 1.0e-10 }
metrics: { window: [10, 40] }      # s
configurations:
  Paper (quasi-static): { inerter: { variable: { flywheel: table4 } } }
  Momentum-consistent: { inerter: { variable: { flywheel: table4, model: momentum } } }
  Slider dynamics: { inerter: { variable: { flywheel: table4, model: slider-dynamics } } }
  Slider dynamics, damped: { inerter: { variable: { flywheel: table4, model: slider-dynamics, slider_damping: 1.7 } } }   # N s/m, damping ratio 0.2
compare:
  - body_acceleration.rms
  - body_acceleration.weighted_rms
  - body_acceleration.peak
  - dynamic_tire_load.rms
  - suspension_travel.rms
  - inertance.max
