# expect-field: omega
name: bad-range
title: from above to
study: inertance-sweep
flywheel: table2
omega: { from: 100, to: 10, step: 1 }   # <-- error
