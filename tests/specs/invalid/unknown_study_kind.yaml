# expect-field: study
name: bad-kind
title: A misspelt study kind
study: inertance-swep   # <-- error
flywheel: table2
omega: { from: 0, to: 10, step: 1 }
