# Paper: "Study of Viscoelastic Rubber Mounts on Vehicle Suspensions with In-Wheel Electric Motors"
#   (journal article; the seed text carries no authors, venue or year)
# Paper text: 003_16a51ce0f608854a.txt. Formerly named seed003_quarter_car (that name still loads, with a DeprecationWarning).
# Seed 003 (003_16a51ce0f608854a.txt), Table 1: CarSim class-A reference vehicle, no motor.
# Unsprung mass = wheel m1 (25 kg) + suspension arm m3 (11.35 kg). Damping c4 is not in
# Table 1; 2388 N s/m is the paper's road-holding optimum (section 3.2), which it keeps
# "to favor ride safety". Tyre damping is not modelled in the paper (0).
name: carsim_class_a_quarter_car
model: quarter_car
source: "'Study of Viscoelastic Rubber Mounts on Vehicle Suspensions with In-Wheel Electric Motors' (journal article; the seed text carries no authors, venue or year); 003_16a51ce0f608854a.txt, Table 1; c4 from section 3.2"
description: "Class-A quarter car without in-wheel motor (default of QuarterCar-v0)"
parameters:
  sprung_mass: 187.5
  unsprung_mass: 36.35
  spring_stiffness: 18000.0
  damping: 2388.0
  tire_stiffness: 230000.0
  tire_damping: 0.0
