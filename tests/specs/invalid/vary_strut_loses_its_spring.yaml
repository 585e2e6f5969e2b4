# expect-field: strut.parallel.0.spring
# A varied strut value is checked as the strut's own: without its spring the body has no
# rest height.
name: bad-strut-vary
study: quarter-car
duration: 1.0
configurations:
  Strut: { strut: { parallel: [ { spring: 22000 }, { damper: 1500 } ] } }
vary:
  strut.parallel.0.spring: [0, 20000]   # <-- error: no static stiffness at 0
