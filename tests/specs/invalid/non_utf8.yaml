# expect-field: syntax
name: bad-bytes
title: "ÿþ not UTF-8"   # <-- error
study: inertance-sweep
