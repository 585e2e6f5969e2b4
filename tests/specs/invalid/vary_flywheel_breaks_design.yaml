# expect-field: vary.inerter.variable.flywheel.inner_diameter.1
name: broken
study: quarter-car
vary:
  inerter.variable.flywheel.inner_diameter: [0.02, 0.5]
configurations:
  Variable: { inerter: { variable: { flywheel: table4 } } }
