# Paper: "Study of Viscoelastic Rubber Mounts on Vehicle Suspensions with In-Wheel Electric Motors"
#   (journal article; the seed text carries no authors, venue or year)
# Paper text: 003_16a51ce0f608854a.txt. Formerly named seed003_in_wheel_s400 (that name still loads, with a DeprecationWarning).
# Seed 003 (003_16a51ce0f608854a.txt): Table 1 vehicle with the Elaphe S400 motor
# (Table 2, 17.6 kg) on two rubber mounts of the Table 3 material (E0 5.9814 MPa,
# E1 0.5261 MPa, C1 0.0045 MPa s) with the optimal geometric factor alpha = 48.94 mm
# (section 3.4), and c4 = 2388 N s/m (section 3.2).
name: carsim_class_a_in_wheel_s400
model: in_wheel_quarter_car
source: "'Study of Viscoelastic Rubber Mounts on Vehicle Suspensions with In-Wheel Electric Motors' (journal article; the seed text carries no authors, venue or year); 003_16a51ce0f608854a.txt, Tables 1-3, sections 3.2 and 3.4"
description: "In-wheel-motor quarter car, S400 motor on Zener rubber mounts"
parameters:
  wheel_mass: 25.0
  motor_mass: 17.6
  arm_mass: 11.35
  chassis_mass: 187.5
  tire_stiffness: 230000.0
  spring_stiffness: 18000.0
  damping: 2388.0
  tire_damping: 0.0
  lower_mount: {alpha: 0.04894, E0: 5.9814e+6, E1: 5.261e+5, C1: 4500.0}
  upper_mount: {alpha: 0.04894, E0: 5.9814e+6, E1: 5.261e+5, C1: 4500.0}
