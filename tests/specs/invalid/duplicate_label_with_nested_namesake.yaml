# expect-field: passive
name: bad-duplicate-nested
title: A configuration label written twice, with a deeper key of the same name between
study: quarter-car
vehicle: table3
road: { step: { height: 0.1 } }
configurations:
  passive:
    inerter:
      passive: { inertance: 6 }
  passive: { inerter: none }   # <-- error
