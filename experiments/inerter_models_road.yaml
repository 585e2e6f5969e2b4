name: inerter-models-road
title: Three models of the variable inerter on an ISO 8608 class C road at 20 m/s
report: inerter-models
report_title: Three models of the variable inerter, on the paper's step and on a random road
study: quarter-car
note: >-
  The same four runs on a class C road at 20 m/s (40 s, metrics over 10-40 s). On a random road
  the flywheel turns slowly: its inertance stays between 2.8 and 3.3 kg and never reaches the
  stop, and the relative velocity changes over tens of milliseconds, slowly for sliders of 38.6 Hz.
  So the models agree: RMS and weighted RMS body acceleration within 0.03 %, RMS tyre load within
  0.07 %, suspension travel alike; the time histories differ by under 1 % of their RMS. Only the
  extremes move: undamped sliders overshoot their balance, so the highest inertance is 5.5 %
  above the paper's (2 % with damping) and the peak body acceleration 1 % above. Where the
  sliders' own dynamics matter is a fast spin-up (a step, a pothole edge), not ride on a road.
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
