# expect-field: slider_damping
name: bad-slider-damping
title: Slider damping on the quasi-static model, where the sliders have no dynamics
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1.0
configurations:
  Variable: { inerter: { variable: { flywheel: table4, slider_damping: 0.5 } } }   # <-- error
