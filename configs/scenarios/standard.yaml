# The standard evaluation suite of `suspension-gym evaluate` and `demo`.
#
# Every policy drives exactly the same roads: each (scenario, seed) road is generated from
# numpy.random.SeedSequence([seed_base, scenario index, seed]), a stream that training
# never draws from (training roads come from the environment's own np_random), so these
# are held-out roads.
#
# Keys per scenario:
#   road   - a road spec in the `envs.roads.road_from_spec` vocabulary; `length` is filled
#            in from the speed and the episode length when absent. Obstacle positions [m]
#            are measured from the front axle's start.
#   speed  - constant forward speed [m/s].
#   kind   - "random" (stationary ISO 8608 road) or "obstacle" (transient event); obstacle
#            scenarios get time-history plots, random ones acceleration PSDs.
name: standard
description: ISO 8608 classes B, C, D at three speeds, and the seed 000/001 obstacles on a class A road
seed_base: 8608
seeds: [0, 1, 2, 3, 4]
episode_length: 10.0   # [s]
start: 5.0             # front-axle start on the road [m], leaves room for the rear axle
scenarios:
  iso_B_10ms: {kind: random, speed: 10.0, road: {iso_class: B}}
  iso_B_20ms: {kind: random, speed: 20.0, road: {iso_class: B}}
  iso_B_30ms: {kind: random, speed: 30.0, road: {iso_class: B}}
  iso_C_10ms: {kind: random, speed: 10.0, road: {iso_class: C}}
  iso_C_20ms: {kind: random, speed: 20.0, road: {iso_class: C}}
  iso_C_30ms: {kind: random, speed: 30.0, road: {iso_class: C}}
  iso_D_10ms: {kind: random, speed: 10.0, road: {iso_class: D}}
  iso_D_20ms: {kind: random, speed: 20.0, road: {iso_class: D}}
  iso_D_30ms: {kind: random, speed: 30.0, road: {iso_class: D}}
  # seed 001 section 3.2.1: +-0.075 m steps at 60 km/h
  step_up:
    kind: obstacle
    speed: 16.6667
    road: {iso_class: A, obstacles: [{type: seed001_step_up, position: 50.0}]}
  step_down:
    kind: obstacle
    speed: 16.6667
    road: {iso_class: A, obstacles: [{type: seed001_step_down, position: 50.0}]}
  cosine_bump:
    kind: obstacle
    speed: 10.0
    road: {iso_class: A, obstacles: [{type: cosine_bump, height: 0.05, length: 1.0, position: 30.0}]}
  pothole:
    kind: obstacle
    speed: 10.0
    road: {iso_class: A, obstacles: [{type: pothole, depth: 0.04, length: 0.6, position: 30.0}]}
  # seed 001 half-sine speed bump, 0.1 m x 5 m (crossed here at 20 km/h, as speed bumps are)
  speed_bump:
    kind: obstacle
    speed: 5.5556
    road: {iso_class: A, obstacles: [{type: seed001_speed_bump, position: 15.0}]}
  # seed 000 section 4.2: 44 mm obstacles at about 12 km/h
  seed000_triangular:
    kind: obstacle
    speed: 3.3333
    road: {iso_class: A, obstacles: [{type: seed000_triangular, position: 10.0}]}
  seed000_rectangular:
    kind: obstacle
    speed: 3.3333
    road: {iso_class: A, obstacles: [{type: seed000_rectangular, position: 10.0}]}
