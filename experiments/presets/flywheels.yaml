# Named flywheel designs. A study names one (`flywheel: table2`) or writes its own inline.
# SI units: density kg/m^3, lengths m, pitch m/rev, spring_constant N/m.
table2:
  # Paper Table 2: reference design (aluminium).
  density: 2700
  outer_diameter: 0.15
  inner_diameter: 0.02
  slot_offset: 0.005
  slot_length: 0.05
  thickness: 0.04
  pitch: 0.025
  spring_constant: 1030
  slot_count: 4
table4:
  # Paper Table 4: the PLA design used in the quarter car. Its slots run past the rim
  # (d_i/2 + a + L = 55 mm > d_o/2 = 50 mm); the equations accept it, the report warns.
  density: 1240
  outer_diameter: 0.10
  inner_diameter: 0.02
  slot_offset: 0.005
  slot_length: 0.04
  thickness: 0.03
  pitch: 0.05
  spring_constant: 1030
  slot_count: 4
