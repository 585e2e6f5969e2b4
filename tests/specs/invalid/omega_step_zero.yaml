# expect-field: step
name: bad-step
title: Zero omega step
study: inertance-sweep
flywheel: table2
omega: { from: 0, to: 10, step: 0 }   # <-- error
