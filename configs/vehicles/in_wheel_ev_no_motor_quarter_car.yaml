# Paper: P.-c. Shi, P.-l. Shi, Q. Zhao, S. Wang, "Vertical Vibration Simulation Analysis of In-wheel
#   Motor Electric Vehicle Suspension", 2016 International Conference on Materials, Manufacturing
#   and Mechanical Engineering (MMME 2016), ISBN 978-1-60595-413-4, 2016
# Paper text: 002_49bcd25fea6c202a.txt. Formerly named seed002_conventional (that name still loads, with a DeprecationWarning).
# Seed 002 (002_49bcd25fea6c202a.txt), Table 1 without the in-wheel motor (m3 = 0).
name: in_wheel_ev_no_motor_quarter_car
model: quarter_car
source: "P.-c. Shi, P.-l. Shi, Q. Zhao, S. Wang, 'Vertical Vibration Simulation Analysis of In-wheel Motor Electric Vehicle Suspension', 2016 International Conference on Materials, Manufacturing and Mechanical Engineering (MMME 2016), ISBN 978-1-60595-413-4, 2016; 002_49bcd25fea6c202a.txt, Table 1 (m1 only)"
description: "Reference quarter car of seed 002 without the in-wheel motor"
parameters:
  sprung_mass: 200.0
  unsprung_mass: 25.0
  spring_stiffness: 18000.0
  damping: 1600.0
  tire_stiffness: 190000.0
  tire_damping: 400.0
