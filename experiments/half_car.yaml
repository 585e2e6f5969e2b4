name: half-car
title: A half car with inerters front and rear, over speed
report: half-car
study: frequency-response
note: >
  An illustrative half car (heave and pitch, one side of a mid-size saloon: the masses and
  geometry of experiments/vehicles/half_car.yaml) with a conventional spring and damper on each
  axle, against an inerter in parallel with them and a damper in series with an inerter beside
  the spring, front and rear (b = 50 kg each), at 10, 20 and 30 m/s. The rear wheel meets the
  road a wheelbase (L = 2.8 m) after the front: in heave the two wheels' inputs nearly cancel
  where that delay is an odd number of half periods (f = (2k+1) V / 2L: 1.8 Hz at 10 m/s), in
  pitch where it is a whole number of periods (f = k V / L). These wheelbase-filter notches move
  up with speed. Gains are per unit road displacement at the front wheel; the H2 measures are
  Smith & Wang's (road velocity white noise, kappa = 5e-7 m^3/cycle) at each run's speed, and
  each layout's changes are from the conventional car at the same speed.
vehicle:
  half_car:
    sprung_mass: 690
    pitch_inertia: 1222
    front_distance: 1.3
    rear_distance: 1.5
    front: { unsprung_mass: 40, tire_stiffness: 200000, suspension_stiffness: 18000, suspension_damping: 1000 }
    rear: { unsprung_mass: 45, tire_stiffness: 200000, suspension_stiffness: 22000, suspension_damping: 1000 }
frequency: { from: 0.3, to: 25, points: 300, scale: log }
kappa: 5e-7
speed: 20
configurations:
  Conventional: {}
  Parallel inerter:
    front: { parallel: [ { spring: 18000 }, { damper: 1000 }, { inerter: 50 } ] }
    rear: { parallel: [ { spring: 22000 }, { damper: 1000 }, { inerter: 50 } ] }
  Series damper-inerter:
    front: { parallel: [ { spring: 18000 }, { series: [ { damper: 1000 }, { inerter: 50 } ] } ] }
    rear: { parallel: [ { spring: 22000 }, { series: [ { damper: 1000 }, { inerter: 50 } ] } ] }
vary:
  speed: [10, 20, 30]
