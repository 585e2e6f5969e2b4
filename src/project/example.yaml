# An example study: one file of experiments/ is one study. Edit it, copy it, or delete it.
# Every key is listed in experiments/REFERENCE.md. `inerterlab plan` shows what a run would
# compute, `inerterlab run` computes it and writes reports/<report>.html and .md.
name: my-study                # names the study's cache entries and its report section
title: A 0.1 m step with and without a 6 kg inerter
study: quarter-car            # time responses of the quarter car (Eqs 9-10)
# A preset of presets/vehicles.yaml, here with one parameter overridden.
vehicle: { preset: table3, suspension_damping: 1500 }   # N s/m
road: { step: { height: 0.1 } }   # m
duration: 5.0                     # s
sample_rate: 1000                 # Hz
# One series per configuration, labelled by its key.
configurations:
  Without inerter: { inerter: none }
  Passive 6 kg: { inerter: { passive: { inertance: 6 } } }       # kg
  # A variable inerter uses a flywheel of presets/flywheels.yaml (or an inline map):
  # Variable (Table 4): { inerter: { variable: { flywheel: table4 } } }
# Any input can vary, by its dotted path (REFERENCE.md lists them): uncomment these lines and
# each configuration is run at every value, the report draws the metrics against it, and
# `inerterlab results my-study` prints the numbers as a table (CSV, JSON or Parquet).
# vary:
#   vehicle.suspension_damping: { from: 500, to: 4000, step: 500 }   # N s/m
# figures:
#   - { x: vehicle.suspension_damping, y: [body_acceleration.rms, dynamic_tire_load.rms, suspension_travel.peak] }
