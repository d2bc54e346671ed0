# Seed 002 (002_49bcd25fea6c202a.txt), Table 1 without the in-wheel motor (m3 = 0).
name: seed002_conventional
model: quarter_car
source: "002_49bcd25fea6c202a.txt, Table 1 (m1 only)"
description: "Reference quarter car of seed 002 without the in-wheel motor"
parameters:
  sprung_mass: 200.0
  unsprung_mass: 25.0
  spring_stiffness: 18000.0
  damping: 1600.0
  tire_stiffness: 190000.0
  tire_damping: 400.0
