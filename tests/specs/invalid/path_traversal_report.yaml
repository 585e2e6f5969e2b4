# expect-field: report
name: bad-report
title: A report name that would write outside reports/
report: ../../outside   # <-- error
study: inertance-sweep
flywheel: table2
omega: { from: 0, to: 10, step: 1 }
