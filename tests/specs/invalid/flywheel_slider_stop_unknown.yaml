# expect-field: slider_stop
name: bad-stop
title: A slider stop that does not exist
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
duration: 1.0
configurations:
  Variable:
    inerter:
      variable:
        flywheel:
          preset: table4
          slider_stop: inside   # <-- error
