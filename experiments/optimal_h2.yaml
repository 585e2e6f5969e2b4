name: optimal-h2
title: "Optimal J1, J3 and J5 against static stiffness: four layouts compared with the conventional suspension"
report: optimal-h2
report_title: "H2-optimal suspensions against static stiffness: J1, J3 and J5 for four layouts (after Smith & Wang 2004)"
study: optimisation
note: >
  After Smith & Wang (2004): at each static stiffness k, the damping (and, for the inerter
  layouts, the inertance and the spring beside it) that minimises one H2 measure under a road
  velocity white noise (kappa = 5e-7 m^3/cycle at 25 m/s) on the Table 3 car: J1 (RMS body
  acceleration), J3 (RMS dynamic tyre load) or J5 (RMS suspension travel), each optimised on
  its own, for the conventional spring and damper, an inerter in parallel with them, a damper
  in series with an inerter, and a damper in series with an inerter and a spring in parallel
  (k1). Each layout and objective is optimised alike, and each optimum's improvement over the
  conventional optimum at the same k is a column of `results` (`h2.J1.improvement`, in %,
  positive: better). Evaluated on the linear model (H2 norms from a Lyapunov equation),
  without time simulation, each optimum by the default global search (REFERENCE.md,
  `global_search`): the tables say how many of its four polished starts reached the optimum
  and mark each value the box decides "on its bound". At 10 kN/m the parallel inerter lowers
  the optimal J1 from 0.6392 to 0.6170 m/s² (3.48 %), the series damper-inerter to 0.6288
  (1.63 %). The bounds decide several optima: J5 of the conventional and parallel layouts
  depends on neither k nor b (a known invariant of the quarter car) and falls with damping up
  to c = 20 kN s/m, the top of its range, so the parallel layout's b at the J5 optimum is
  arbitrary (the search stops wherever it lands, and only c and J5 mean anything); the series
  layout wants b at its 1000 kg top for J5 at every stiffness and for J3 at 10 and 20 kN/m.
  The parallel layout's J3 wants no inerter up to 80 kN/m: b sits at its 0.1 kg floor, so
  there its J3 is a hair above the conventional one instead of equal to it.
vehicle: table3
configurations:
  conventional:
    strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c } ] }
  parallel:
    strut: { parallel: [ { spring: 20000, name: k }, { damper: 1500, name: c }, { inerter: 10, name: b } ] }
  series:
    strut:
      parallel:
        - { spring: 20000, name: k }
        - series: [ { damper: 1500, name: c }, { inerter: 10, name: b } ]
  series with k1:
    strut:
      parallel:
        - { spring: 20000, name: k }
        - series:
            - { damper: 1500, name: c }
            - parallel: [ { inerter: 10, name: b }, { spring: 50000, name: k1 } ]
variables:
  strut.c: [100, 20000]          # N s/m
  strut.b: [0.1, 1000]           # kg
  strut.k1: [100, 1000000]       # N/m (the series layout with a spring across its inerter)
objectives: [ minimise h2.J1, minimise h2.J3, minimise h2.J5 ]
for_each:
  strut.k: [10000, 20000, 40000, 60000, 80000, 100000, 120000]   # N/m
compare_to: conventional
