# expect-field: pitch
name: fine-pitch
study: inertance-sweep
flywheel: { preset: table2, pitch: 1e-300 }
omega: [0, 10]
