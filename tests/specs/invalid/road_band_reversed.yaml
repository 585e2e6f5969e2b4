# expect-field: band
name: bad-road-band_reversed
study: quarter-car
road: { speed: 20, iso8608: { class: C, seed: 1, band: [2.83, 0.011] } }
duration: 2.0
configurations:
  Without inerter: { inerter: none }
