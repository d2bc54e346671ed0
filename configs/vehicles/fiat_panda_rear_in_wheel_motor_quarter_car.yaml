# Paper: P. Dukalski, B. Bedkowski, K. Parczewski, H. Wnek, A. Urbas, K. Augustynek, "Dynamics of
#   the vehicle rear suspension system with electric motors mounted in wheels", Eksploatacja i
#   Niezawodnosc - Maintenance and Reliability (www.ein.org.pl), 2019
# Paper text: 000_2757edbcc49af7e7.txt. Formerly named seed000_panda_rear_motor (that name still loads, with a DeprecationWarning).
# Seed 000 (000_2757edbcc49af7e7.txt): Fiat Panda III rear suspension, one wheel, with the
# KOMEL SMZs200S32 in-wheel motor masses, as a quarter car.
# Sprung mass: one of the "two concentrated masses (180 kg)" of section 5, per wheel.
# Unsprung mass, Table 2 per wheel: the 34.6 kg of fiat_panda_rear_quarter_car (half twist beam,
# axle shaft, wheel disk, brake drum, rim, tyre) + stator 24 + rotor 12 = 70.6 kg; the
# motor is rigidly fixed to the beam (anchor disc, section 3), so it is plain unsprung mass.
# Spring and damper: unchanged, k = 1.8e4 N/m and c = 2.4e3 N s/m (Table 3; section 4.2:
# "the stiffness of the suspension spring and damping coefficient ... are the same for
# both configurations").
# Tyre: the nonlinear contact of Table 4 (5.2e5 N/m, exponent 1.1, 4.8e3 N s/m); the
# linear tyre_stiffness is its tangent at the static load W = 250.6 kg * g (see
# fiat_panda_rear_quarter_car.yaml).
name: fiat_panda_rear_in_wheel_motor_quarter_car
model: quarter_car
source: "P. Dukalski, B. Bedkowski, K. Parczewski, H. Wnek, A. Urbas, K. Augustynek, 'Dynamics of the vehicle rear suspension system with electric motors mounted in wheels', Eksploatacja i Niezawodnosc - Maintenance and Reliability (www.ein.org.pl), 2019; 000_2757edbcc49af7e7.txt, Tables 2-4 and section 5 (with motor masses)"
description: "Fiat Panda III rear corner with in-wheel motor masses, Adams contact of Table 4"
parameters:
  sprung_mass: 180.0
  unsprung_mass: 70.6
  spring_stiffness: 18000.0
  damping: 2400.0
  tire_stiffness: 351549.75
  tire_damping: 4800.0
effects:
  tire_contact: {stiffness: 5.2e+5, exponent: 1.1, damping: 4800.0}
