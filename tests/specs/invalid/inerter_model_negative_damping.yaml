# expect-field: slider_damping
name: bad-slider-damping-sign
title: Negative slider damping in a strut's variable inerter
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1.0
configurations:
  Strut:
    strut:
      parallel:
        - { spring: 22000 }
        - { damper: 1500 }
        - { variable_inerter: { flywheel: table4, model: slider-dynamics, slider_damping: -1 } }   # <-- error
