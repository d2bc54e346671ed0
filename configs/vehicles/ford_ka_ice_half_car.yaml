# Paper: "Variation Ride Comfort of a Converted Electric Vehicle Using 6 DOF Vehicle Vibration
#   Model" (original article; the seed text carries no authors, venue or year)
# Paper text: 001_01f27f058d4b0ec3.txt. Formerly named seed001_ice (that name still loads, with a DeprecationWarning).
# Seed 001 (001_01f27f058d4b0ec3.txt): Ford Ka before conversion (ICE).
# Table 4 (fixed parameters) and Table 5 "Unmodified vehicle" column. The suspension
# damper is 2200 N s/m in tension (rebound) and 650 N s/m in compression (Table 4); the
# linear model uses the symmetric equivalent (2200 + 650) / 2 = 1425 N s/m (the paper's
# Table 5 note: "an equivalent damping value was adopted"); switch the asymmetry on with
# the damper_asymmetry effect. Tyre damping is not given (0).
name: ford_ka_ice_half_car
model: half_car
source: "'Variation Ride Comfort of a Converted Electric Vehicle Using 6 DOF Vehicle Vibration Model' (original article; the seed text carries no authors, venue or year); 001_01f27f058d4b0ec3.txt, Tables 4-5 (unmodified vehicle)"
description: "6-DOF half car with two seats, Ford Ka ICE"
parameters:
  body_mass: 441.50
  pitch_inertia: 423.45
  front_unsprung_mass: 11.0
  rear_unsprung_mass: 11.0
  front_seat_mass: 85.0
  rear_seat_mass: 84.0
  front_spring_stiffness: 15800.0
  rear_spring_stiffness: 15800.0
  front_damping: 1425.0
  rear_damping: 1425.0
  front_tire_stiffness: 180000.0
  rear_tire_stiffness: 180000.0
  front_seat_stiffness: 15000.0
  rear_seat_stiffness: 15000.0
  front_seat_damping: 500.0
  rear_seat_damping: 500.0
  cg_to_front_axle: 1.2550
  cg_to_rear_axle: 1.1650
  front_seat_offset: 0.2568
  rear_seat_offset: 1.0289
