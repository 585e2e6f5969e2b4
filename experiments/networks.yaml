name: networks
title: Suspension networks in the frequency domain (after Smith & Wang 2004)
report: networks
study: frequency-response
note: >
  Four suspensions on the Table 3 car, compared by their linear frequency responses, modes and
  Smith & Wang's H2 measures (road velocity white noise, kappa = 5e-7 m^3/cycle at 25 m/s):
  the conventional spring and damper, an inerter in parallel with them (the paper's layout),
  a damper in series with an inerter beside the spring, and the same with a spring across the
  inerter. The inertance b of the three inerter layouts is swept; the conventional car is the
  reference of the H2 table. The RMS responses on an ISO 8608 class C road at 25 m/s are
  predicted from its spectrum, ISO 2631-1 weighted comfort included.
vehicle: table3
frequency: { from: 0.1, to: 30, points: 300, scale: log }
kappa: 5e-7
speed: 25
road: { speed: 25, iso8608: { class: C, seed: 1 } }
configurations:
  Conventional:
    inerter: none
  Parallel inerter:
    strut: { parallel: [ { spring: 22000 }, { damper: 1500 }, { inerter: 6, name: b } ] }
  Series damper-inerter:
    strut: { parallel: [ { spring: 22000 }, { series: [ { damper: 1500 }, { inerter: 6, name: b } ] } ] }
  Series, spring across the inerter:
    strut:
      parallel:
        - { spring: 22000 }
        - series: [ { damper: 1500 }, { parallel: [ { inerter: 6, name: b }, { spring: 10000 } ] } ]
vary:
  strut.b: [5, 20, 50, 100, 200, 400]
