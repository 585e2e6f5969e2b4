name: step-response
title: Quarter car over a 0.1 m step without inerter, with a passive and with a variable inerter
report: paper
figure: 8
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }   # m
duration: 5.0                      # s (reproduces Table 6 to 0.01 %)
sample_rate: 1000                  # Hz
solver: { rtol: 1.0e-9, atol: 1.0e-12 }
metrics: { rise_low: 0.1, rise_high: 0.9, settling_band: 0.02 }
configurations:
  Without inerter: { inerter: none }
  Passive inerter: { inerter: { passive: { inertance: 6 } } }    # kg, Soong's optimum [5]
  Variable inerter: { inerter: { variable: { flywheel: table4 } } }
paper:
  # Table 5, converted to SI: rise times in s (the paper prints ms), settling times in s,
  # overshoot as printed (the paper's unit is "%").
  table5:
    body_acceleration:
      Without inerter: { rise_time: 0.013721, overshoot: 0.658, settling_time: 2.43 }
      Passive inerter: { rise_time: 0.012714, overshoot: 0.667, settling_time: 2.28 }
      Variable inerter: { rise_time: 0.012222, overshoot: 0.667, settling_time: 2.23 }
    dynamic_tire_load:
      Without inerter: { rise_time: 0.0007949, overshoot: 0.658, settling_time: 2.18 }
      Passive inerter: { rise_time: 0.0007943, overshoot: 0.704, settling_time: 2.03 }
      Variable inerter: { rise_time: 0.0007909, overshoot: 0.704, settling_time: 1.84 }
  # Table 6: RMS values (m/s^2, N) and improvement over "Without inerter" (%).
  table6:
    Without inerter: { rms_body_acceleration: 2.0046, rms_dynamic_tire_load: 1178.81 }
    Passive inerter: { rms_body_acceleration: 1.9644, improvement_body_acceleration: 2.0, rms_dynamic_tire_load: 1240.26, improvement_dynamic_tire_load: -5.2 }
    Variable inerter: { rms_body_acceleration: 1.9625, improvement_body_acceleration: 2.1, rms_dynamic_tire_load: 1229.78, improvement_dynamic_tire_load: -4.3 }
