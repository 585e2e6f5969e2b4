# expect-field: vary.inerter.passive.inertance
name: nothing-to-vary
study: quarter-car
vary:
  inerter.passive.inertance: [2, 4, 6]
configurations:
  Without inerter: { inerter: none }
