# expect-field: densty
name: bad-unknown-flywheel
title: A misspelt flywheel parameter
study: inertance-sweep
flywheel:
  preset: table2
  densty: 8000   # <-- error
omega: { from: 0, to: 10, step: 1 }
