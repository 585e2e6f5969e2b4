# expect-field: name
name: ../../../tmp/escape   # <-- error
title: A name that would write outside reports/
study: inertance-sweep
flywheel: table2
omega: { from: 0, to: 10, step: 1 }
