# Paper: P.-c. Shi, P.-l. Shi, Q. Zhao, S. Wang, "Vertical Vibration Simulation Analysis of In-wheel
#   Motor Electric Vehicle Suspension", 2016 International Conference on Materials, Manufacturing
#   and Mechanical Engineering (MMME 2016), ISBN 978-1-60595-413-4, 2016
# Paper text: 002_49bcd25fea6c202a.txt. Formerly named seed002_in_wheel (that name still loads, with a DeprecationWarning).
# Seed 002 (002_49bcd25fea6c202a.txt), Table 1: 1/4 vehicle of an in-wheel-motor EV.
# The 20 kg in-wheel motor (m3) is added to the 25 kg unsprung mass (m1): 45 kg.
name: in_wheel_ev_quarter_car
model: quarter_car
source: "P.-c. Shi, P.-l. Shi, Q. Zhao, S. Wang, 'Vertical Vibration Simulation Analysis of In-wheel Motor Electric Vehicle Suspension', 2016 International Conference on Materials, Manufacturing and Mechanical Engineering (MMME 2016), ISBN 978-1-60595-413-4, 2016; 002_49bcd25fea6c202a.txt, Table 1 (m1 25 kg + motor m3 20 kg)"
description: "In-wheel-motor quarter car, ISO B road study; unsprung mass swept 45 -> 60 kg in the paper"
parameters:
  sprung_mass: 200.0
  unsprung_mass: 45.0
  spring_stiffness: 18000.0
  damping: 1600.0
  tire_stiffness: 190000.0
  tire_damping: 400.0
