# expect-field: omega.1
name: bad-omega-order
title: Speeds out of order
study: inertance-sweep
flywheel: table2
omega: [100, 3, 50, 0]   # <-- error: the table and the curve follow the list
