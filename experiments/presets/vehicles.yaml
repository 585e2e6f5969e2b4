# Named quarter vehicles. SI units: masses kg, stiffnesses N/m, damping N s/m.
table3:
  # Paper Table 3: a passenger car (after Soong [5]).
  sprung_mass: 317.5
  unsprung_mass: 45.4
  suspension_stiffness: 22000
  suspension_damping: 1500
  tire_stiffness: 192000
