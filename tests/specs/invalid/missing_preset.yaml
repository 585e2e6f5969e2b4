# expect-field: flywheel
name: bad-preset
title: A preset nobody defined
study: inertance-sweep
flywheel: table9   # <-- error
omega: { from: 0, to: 10, step: 1 }
