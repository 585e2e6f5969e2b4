# An illustrative half car (one side of a mid-size saloon), for
#   inerterlab response --vehicle experiments/vehicles/half_car.yaml --speed 20 --frequency 0.5:20:40
# Keys: experiments/REFERENCE.md, `half_car` and `axle`.
half_car:
  sprung_mass: 690            # kg
  pitch_inertia: 1222         # kg m^2, about the centre of mass
  front_distance: 1.3         # m, centre of mass to the front axle
  rear_distance: 1.5          # m
  front:
    unsprung_mass: 40         # kg
    tire_stiffness: 200000    # N/m
    suspension_stiffness: 18000
    suspension_damping: 1000
  rear:
    unsprung_mass: 45
    tire_stiffness: 200000
    strut:                    # a parallel inerter beside the rear spring and damper
      parallel:
        - { spring: 22000 }
        - { damper: 1000 }
        - { inerter: 50 }
