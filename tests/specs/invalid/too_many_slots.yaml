# expect-field: slot_count
name: many-slots
study: inertance-sweep
flywheel: { preset: table2, slot_count: 1e15 }
omega: [0, 10]
