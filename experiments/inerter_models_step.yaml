name: inerter-models-step
title: Three models of the variable inerter on the paper's 0.1 m step
report: inerter-models
study: quarter-car
note: >-
  The paper's variable inerter (Table 4 flywheel, Table 3 car) in three models, with a fourth run
  giving the sliders a damping ratio of 0.2. Paper: F = b(omega) dv/dt, sliders always at their
  spring balance. Momentum-consistent: F = d(b v)/dt = (b + v db/dv) dv/dt, i.e. Newton's law for a
  flywheel whose inertia changes; same sliders. Slider dynamics: each slider a 17.5 g mass on its
  1030 N/m spring (natural frequency 38.6 Hz), meeting the slot's ends as plastic contacts. What
  it shows: the step spins the flywheel from rest past its 163 rad/s stop speed within 4 ms, far
  faster than a slider can follow. The paper's b(t) is at the stop (5.17 kg) at 4 ms; real sliders
  are still near rest (2.9 kg) and reach the stop only at about 10 ms, and moving out on a fast
  flywheel they brake it, which pushes the body: body acceleration at 8 ms is 24.2 m/s^2 against
  the paper's 16.7, and the peak rises 6.6 % (22.7 to 24.2 m/s^2; 0.6 % below the paper's with
  slider damping). When the flywheel slows back through the stop speed (40 and 90 ms) the
  paper's sliders leave the stop at once, real ones some milliseconds later, and the momentum
  model's coefficient b + v db/dv rises to about 16 kg just below the stop speed, against b = 5.2
  kg (Eq 7's slider position is steep there), so at 41 ms its body acceleration is 6.8 m/s^2 against
  the paper's 10.7. These are transients of the first 0.1 s: over the 5 s record the RMS body
  acceleration differs by 0.1 % (momentum) and 0.5 % (sliders; 0.15 % damped), the RMS tyre load
  by 0.2-0.7 %, the peak travel by up to 0.2 %. So Table 6 stands under every model; Table 5-type peak
  and rise measures of the first milliseconds depend on a slider dynamics the paper leaves out.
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
