name: variable-inerter-response
title: The variable inerter in the frequency domain (describing functions)
report: variable-inerter-response
study: frequency-response
note: >
  The paper's variable inerter (Table 4 flywheel, in parallel with the Table 3 spring and
  damper) is not linear: its inertance follows the flywheel's speed, so its gain depends on how
  hard the road drives it. Each curve is a describing function: the steady-state fundamental of
  the response to a sine road of the given amplitude, found by simulating every frequency. The
  passive inerters fixed at the flywheel's lowest (sliders at rest) and highest (sliders at the
  stop) inertance bracket it; the conventional car is the reference.
vehicle: table3
frequency: { from: 0.3, to: 20, points: 40, scale: log }
amplitudes: [0.002, 0.01, 0.05]
road: { speed: 20, iso8608: { class: C, seed: 1 } }
configurations:
  Conventional:
    inerter: none
  Passive, sliders at rest:
    inerter: { passive: { inertance: 2.813 } }
  Passive, sliders at the stop:
    inerter: { passive: { inertance: 5.166 } }
  Variable inerter (Table 4):
    inerter: { variable: { flywheel: table4 } }
