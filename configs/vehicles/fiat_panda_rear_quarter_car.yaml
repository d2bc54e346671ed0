# Paper: P. Dukalski, B. Bedkowski, K. Parczewski, H. Wnek, A. Urbas, K. Augustynek, "Dynamics of
#   the vehicle rear suspension system with electric motors mounted in wheels", Eksploatacja i
#   Niezawodnosc - Maintenance and Reliability (www.ein.org.pl), 2019
# Paper text: 000_2757edbcc49af7e7.txt. Formerly named seed000_panda_rear (that name still loads, with a DeprecationWarning).
# Seed 000 (000_2757edbcc49af7e7.txt): Fiat Panda III rear suspension, one wheel, no
# in-wheel motor, as a quarter car.
# Sprung mass: one of the "two concentrated masses (180 kg)" added for the body weight
# (section 5), read as 180 kg per wheel.
# Unsprung mass, Table 2 per wheel: half of the 20.2 kg twist beam (10.1) + axle shaft 1.4
# + wheel disk 1.9 + brake drum 5.3 + rim 8.9 + tyre 7.0 = 34.6 kg. (The beam pivots on the
# body, so its true unsprung share is below one half; Table 2 gives no pivot geometry.)
# Spring and damper: the validated values of Table 3 / section 5, k = 1.8e4 N/m and
# c = 2.4e3 N s/m, taken as acting vertically at the wheel (Table 3's mounting points give
# no beam pivot, so no motion ratio can be derived).
# Tyre: the nonlinear unilateral contact of Table 4 (5.2e5 N/m, exponent 1.1, 4.8e3 N s/m)
# is switched on below; the linear tyre_stiffness is its tangent stiffness at the static
# load, 1.1 * 5.2e5 * delta0**0.1 with delta0 = (W / 5.2e5)**(1/1.1), W = 214.6 kg * g, used
# only by the linearised model (equilibrium, modal analysis, step-size choice).
name: fiat_panda_rear_quarter_car
model: quarter_car
source: "P. Dukalski, B. Bedkowski, K. Parczewski, H. Wnek, A. Urbas, K. Augustynek, 'Dynamics of the vehicle rear suspension system with electric motors mounted in wheels', Eksploatacja i Niezawodnosc - Maintenance and Reliability (www.ein.org.pl), 2019; 000_2757edbcc49af7e7.txt, Tables 2-4 and section 5 (no motor)"
description: "Fiat Panda III rear corner without in-wheel motor, Adams contact of Table 4"
parameters:
  sprung_mass: 180.0
  unsprung_mass: 34.6
  spring_stiffness: 18000.0
  damping: 2400.0
  tire_stiffness: 346628.24
  tire_damping: 4800.0
effects:
  tire_contact: {stiffness: 5.2e+5, exponent: 1.1, damping: 4800.0}
