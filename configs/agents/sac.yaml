# SAC hyperparameters, keyed by environment id (rl-baselines3-zoo layout) or by an
# experiment name with an `env` entry. Run keys (n_timesteps, n_envs, normalize, env_kwargs,
# eval_freq, eval_episodes, checkpoint_freq, policy) are documented in
# suspension_gym.agents.hyperparams.RUN_KEYS; every other key is a keyword of
# stable_baselines3.SAC and is checked against its signature.
#
# Training episodes do not end at the bump-stop limit (train_env_kwargs: termination
# penalize): the travel term keeps growing past the limit instead, weighted 10x so that
# it acts as a barrier. The default's per-step termination penalty (5 per remaining step)
# makes single rewards of -5000 that swamp the critic; with it SAC stalls at ~35 % of the
# LQR gain, without it it passes 75-90 % within 20k steps. Without the 10x weight the half
# car learns to run into the limit. Evaluation always uses the task itself (env_kwargs).
#
# Full-state agent: SAC against the LQR bound with the same information. The observation is
# the sensor set below plus the full state (vehicle, Wk filter and road states: what the
# LQR feeds back); the sensor-only agent is QuarterCar-v0-sensors.
suspension_gym/QuarterCar-v0:
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
    # Training roads are class C only. The episode's class is hidden from the agent and
    # scales the cost-to-go 4x (B vs C), which the critic sees as noise; the optimal (LQR)
    # gain does not depend on the class. Evaluation is on the defaults (B and C).
    road: {iso_classes: [C]}
  learning_rate: lin_0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  # A linear actor (the LQR is linear in these signals) and a small critic learn fastest.
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 10000
  eval_episodes: 16
  checkpoint_freq: 50000


# The same agent on sensor-like observations only: the default sensors plus three signals a
# production system estimates online - tyre deflection (from the wheel accelerometer and
# strut sensors), body velocity (integrated accelerometer) and the Wk-weighted body
# acceleration (the ISO filter applied to the accelerometer). A memoryless linear map of
# them reaches 99 % of the LQR's improvement (static output-feedback bound,
# agents/bounds.py; 98.5 % in simulation when fitted to the LQR's actions), but with this
# partial observation the critic's Q(o, a) is not Markov and SAC plateaus at 75-85 %.
QuarterCar-v0-sensors:
  env: suspension_gym/QuarterCar-v0
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
    # Training roads are class C only. The episode's class is hidden from the agent and
    # scales the cost-to-go 4x (B vs C), which the critic sees as noise; the optimal (LQR)
    # gain does not depend on the class. Evaluation is on the defaults (B and C).
    road: {iso_classes: [C]}
  learning_rate: lin_0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  # A linear actor (the LQR is linear in these signals) and a small critic learn fastest.
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 10000
  eval_episodes: 16
  checkpoint_freq: 50000

# Limits agent: the same car with nonlinear effects, where LQR is no longer optimal. The
# force is limited to 1000 N and 20 kN/s, soft bump stops engage after 50 mm of travel (the
# episode ends at 80 mm) and the tyre can leave the road.
#
# The agent is a residual on the constrained MPC of the car with the task's reward-optimised
# passive damper (action: passive_mpc_residual, agents/actions.py; residual policy learning,
# Silver et al. 2018, Johannink et al. 2019). On the nominal damper (2388 N s/m) no controller
# beat the optimised passive damper (1350 N s/m, simulated): the slew limit keeps the actuator
# from cancelling the stiff damper's fast forces (MPC -39 reward, clipped LQR -76 on 64
# held-out episodes). On the optimised damper the same MPC beats it (agents/limits_eval.py,
# mpc-optimised-passive). The residual's output layer starts at zero, so the untrained agent
# is that MPC; residual_scale 0.2 bounds the residual to +-200 N (one slew step).
#
# The drift: every run without a critic burn-in lost its base within the first 2.5k steps
# after the warm-up, whatever the learning rate (3e-5 to 3e-4), residual scale (0.1 to 1),
# initial entropy coefficient (1, 0.1, 0.01), batch (256, 1024) or training reward (the
# task's own or the shaped one below), with the observation statistics frozen at 5k steps in
# every run (evaluation reward of the MPC residual: -904 -> -1135 to -3356; of the passive
# residual: -932 -> -4019). The actor's first updates follow a critic fitted to the uniform
# random warm-up actions, whose action gradient is wrong near the base. critic_burn_in keeps
# the actor fixed until the critic has fitted the base's own (noisy) behaviour for 15k steps;
# then the runs fell at most 14 below their base after the burn-in (46 on the task's own
# reward) and came back, and a 40k run ended within 0.2 % of its best. Training on the task's
# own reward (B and C roads, termination) was worse than on the shaped one (-919 vs -901 at
# 30k on the evaluation episodes). Plain SAC (linear or [64, 64] actor, sensor or full-state
# observations, increments of the delivered force, lower target entropy, TD3) and the
# residual on the clipped LQR of the nominal car never beat the optimised passive damper.
QuarterCar-v0-limits:
  env: suspension_gym/QuarterCar-v0
  n_timesteps: 80000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  normalize_until: 5000
  action: passive_mpc_residual
  residual_scale: 0.2
  critic_burn_in: 20000
  env_kwargs:
    # actuator_force: the force the rate-limited actuator actually delivers (the MPC's slew
    # constraint starts from it); full_state: what the MPC feeds back.
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed,
                   actuator_force]
    full_state: true
    effects:
      actuator_limits: {max_force: 1000.0, max_rate: 20000.0}
      bump_stop: {clearance: 0.05, stiffness: 100000.0}
      tire_liftoff: {}
    termination: {travel_limit: 0.08}
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
    road: {iso_classes: [C]}
  learning_rate: lin_0.0001
  buffer_size: 100000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  ent_coef: auto_0.01
  target_entropy: -3.0
  policy_kwargs: {net_arch: {pi: [64, 64], qf: [64, 64]}}
  eval_freq: 5000
  eval_episodes: 16
  checkpoint_freq: 10000

# In-wheel-motor agent: the seed 003 quarter car with the Elaphe S400 motor on rubber mounts
# (InWheelQuarterCar-v0 defaults, vehicle carsim_class_a_in_wheel_s400, 10 states). Full-state
# agent as for QuarterCar-v0: the same sensors plus every state (chassis, arm, motor, wheel,
# the two mount branches, Wk filter and road: what the LQR feeds back); the hyperparameters
# are QuarterCar-v0's but for the entropy target and the steps (below). The plant is linear
# and the LQR is again the bound without preview.
suspension_gym/InWheelQuarterCar-v0:
  n_timesteps: 100000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
    # Training roads are class C only (as for QuarterCar-v0: the hidden class scales the
    # cost-to-go, not the optimal gain). Evaluation is on the defaults (B and C).
    road: {iso_classes: [C]}
  learning_rate: lin_0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  # Less exploration noise than the automatic target (-1): with QuarterCar-v0's settings
  # (target -1, 200k steps) the agent plateaued at ~85 % of the LQR's reward gain on the
  # validation episodes from 40k steps on, no better than the optimised passive damper;
  # with -3 it reached 91 % at 80k steps (the shipped agent, agents/models/.../in_wheel).
  target_entropy: -3.0
  # A linear actor (the LQR is linear in these signals) and a small critic learn fastest.
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 10000
  eval_episodes: 16
  checkpoint_freq: 50000

# Half-car agents: the Ford Ka half car. HalfCar-v0's default vehicle is the EV conversion
# (ford_ka_ev_half_car); HalfCar-v0-ice trains the unconverted car for the comparison. Observations:
# the seat, body, wheel, strut and tyre sensors plus the full state.
suspension_gym/HalfCar-v0:
  n_timesteps: 150000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  env_kwargs:
    observations: [seat_acc_front, seat_acc_rear, body_acc_front, body_acc_rear, wheel_acc_front,
                   wheel_acc_rear, susp_defl_front, susp_defl_rear, susp_vel_front, susp_vel_rear,
                   tire_defl_front, tire_defl_rear, seat_acc_front_w, seat_acc_rear_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
  learning_rate: 0.0003
  buffer_size: 150000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  # With the 10x travel weight of the quarter car the half car's actor saturated early and
  # pitched the body into the travel limit for good; here the travel term keeps its task
  # weight and VecNormalize scales the rewards. A linear actor on the full state (the LQR's
  # information) reaches ~100 % of the LQR's gain; a [64, 64] actor on the sensors alone
  # reached ~36 % in 150k steps.
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 25000
  eval_episodes: 16
  checkpoint_freq: 50000

HalfCar-v0-ice:
  env: suspension_gym/HalfCar-v0
  n_timesteps: 150000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  env_kwargs:
    vehicle: ford_ka_ice_half_car
    observations: [seat_acc_front, seat_acc_rear, body_acc_front, body_acc_rear, wheel_acc_front,
                   wheel_acc_rear, susp_defl_front, susp_defl_rear, susp_vel_front, susp_vel_rear,
                   tire_defl_front, tire_defl_rear, seat_acc_front_w, seat_acc_rear_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
  learning_rate: 0.0003
  buffer_size: 150000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  # With the 10x travel weight of the quarter car the half car's actor saturated early and
  # pitched the body into the travel limit for good; here the travel term keeps its task
  # weight and VecNormalize scales the rewards. A linear actor on the full state (the LQR's
  # information) reaches ~100 % of the LQR's gain; a [64, 64] actor on the sensors alone
  # reached ~36 % in 150k steps.
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 25000
  eval_episodes: 16
  checkpoint_freq: 50000

# Preview agent: QuarterCar-v0's full-state agent plus the task's road
# preview (25 heights 0.01-0.25 s ahead of the tyre from the default preview sensor: 2 mm
# height noise, +5 cm distance error, 20 ms latency). The exact H2 preview controller
# (`lqr-preview`) is linear in the state and the previewed heights, and with preview times in
# seconds the sensor's latency is a fixed shift of those heights, so a linear actor can
# express it; the critic is QuarterCar-v0's. The best periodic evaluation came at 10k steps
# (45 % better than passive on the evaluation roads); after it the tyre-load ratio crept up
# (0.21 -> 0.26 by 80k steps, a_w and travel unchanged), the drift seen on the limits task,
# so the run is short and the best evaluation is what ships (the shipped agent comes from a
# run of this entry stopped at 90k steps).
suspension_gym/QuarterCarPreview-v0:
  n_timesteps: 50000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
    road: {iso_classes: [C]}
  learning_rate: lin_0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 10000
  eval_episodes: 16
  checkpoint_freq: 50000

# Comfort-weighted preview agent: the preview task with the tyre-load term weighted 0.1 and the
# effort term 0.3 (defaults 1 and 0.1). The default reward's optimum spends the preview mostly
# on road holding (the preview LQR's a_w is 20 % below the reward-optimal passive damper's at
# a 44 % lower tyre load); this weighting moves the optimum to the comfort end of the preview
# frontier. Exact preview LQR of these weights (ISO C, 20 m/s, ideal sensor, 0.23 s of
# preview: the 0.25 s less the 20 ms latency): a_w 48 % and RMS tyre load 10 % below the
# default task's reward-optimal passive damper, RMS travel 8 mm, RMS force 660 N.
# Training differs from the preview entry above in three ways. The roads are the task's own
# (B and C): with the sensor's fixed 2 mm height noise a class B road has half the signal to
# noise of class C, so the best gain on the preview depends on the class; trained on C alone
# (learning rate lin_0.001, batches of 256) the run drifted on the evaluation roads (reward
# -273 at 10k steps, -335 at 60k; tyre-load ratio 0.31 -> 0.41), trained on B and C it stayed
# within 2 % of its best (-274). Learning rate lin_0.0003 and batches of 1024 (the linear
# actor's 25 preview weights take noise-sized Adam steps, and their force noise costs tyre
# load) give a better best, -265 at 20k steps, and a slower drift after it (-277 at 40k; two
# thirds of its tyre-load rise come from the VecNormalize statistics alone, which keep
# shrinking towards the learned policy's state variances: the 20k model with the 40k
# statistics scores -269). Periodic evaluations every 2.5k steps; the best one ships.
QuarterCarPreview-v0-comfort:
  env: suspension_gym/QuarterCarPreview-v0
  n_timesteps: 40000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
    reward: {road_holding: 0.1, effort: 0.3}
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
  learning_rate: lin_0.0003
  buffer_size: 200000
  batch_size: 1024
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 2500
  eval_episodes: 16
  checkpoint_freq: 50000

# The same agent on the ideal preview sensor (preview_sensor: {}: no height noise, distance
# error or latency): what the comfort weighting gives when the preview is exact. Training
# as above; with the ideal sensor the run does not drift (final within 1 % of its best).
QuarterCarPreview-v0-comfort-ideal:
  env: suspension_gym/QuarterCarPreview-v0
  n_timesteps: 40000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
    reward: {road_holding: 0.1, effort: 0.3}
    preview_sensor: {}
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
  learning_rate: lin_0.0003
  buffer_size: 200000
  batch_size: 1024
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 2500
  eval_episodes: 16
  checkpoint_freq: 50000

# The comfort-weighted agent on the default sensor as a residual on noisy-preview
# (action: noisy_preview_residual, agents/actions.py): the best memoryless linear gain for the
# sensor (agents/preview_noise.py), which the plain agent above reaches only 90 % of. The
# output layer starts at zero, so the untrained agent is that controller; residual_scale 0.03
# bounds the residual to +-45 N (the base's RMS force is ~440 N). Residual recipe of the
# limits agent: the critic alone for the first 20k steps (critic_burn_in), observation
# statistics frozen after the 5k warm-up, [64, 64] actor; learning rate lin_3e-5.
# Learning adds nothing here: from the first actor updates after the burn-in every run moved
# to lower a_w and higher tyre load and a lower validation reward (16 episodes; base -220.5):
# residual_scale 0.1, lin_1e-4, burn-in 15k: -316 at 17.5k, -302 at 50k (tyre-load ratio
# 0.283 -> 0.419); this entry: -220.9 at 22.5k, -232.7 at 50k (0.283 -> 0.329); the same with
# a linear actor (which can only move the gain off the model's optimum): -227.8 at 50k. The best
# evaluation, the one shipped, is the untrained residual, i.e. noisy-preview itself. The base
# is already the cost-optimal memoryless linear gain of the model (a gain scheduled on road
# class and speed would lower its predicted mean cost by 0.3 %); what it lacks is memory (each
# road point is measured some 25 times on its way in), which a memoryless actor cannot add.
QuarterCarPreview-v0-comfort-residual:
  env: suspension_gym/QuarterCarPreview-v0
  n_timesteps: 50000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  normalize_until: 5000
  action: noisy_preview_residual
  residual_scale: 0.03
  critic_burn_in: 20000
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
    reward: {road_holding: 0.1, effort: 0.3}
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
  learning_rate: lin_0.00003
  buffer_size: 100000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  ent_coef: auto_0.01
  target_entropy: -3.0
  policy_kwargs: {net_arch: {pi: [64, 64], qf: [64, 64]}}
  eval_freq: 2500
  eval_episodes: 16
  checkpoint_freq: 10000

# The comfort-weighted agent on the default sensor reading the fused preview
# (observation: fused_preview, agents/preview_fusion.py): every road point is measured ~25
# times on its way in, and a Kalman filter in the road frame (the sensor's height noise and
# latency known, the road a random walk of the task's mean intensity) combines the readings
# and realigns them on the wheel now before the network sees them. Plain SAC otherwise (no
# classical controller in the action): the settings of QuarterCarPreview-v0-comfort above.
# Validation (16 episodes): best -219.9 at 20k (seed 0), -213.9 at 15k (seed 1); both runs
# drift after it (final -232.5 / -243.8: travel 25 -> 40 mm, a_w flat or up), freezing the
# observation statistics at 10k did not change that (seed 1: the same -239 at 17.5k), so the
# best evaluation ships.
QuarterCarPreview-v0-comfort-fused:
  env: suspension_gym/QuarterCarPreview-v0
  n_timesteps: 40000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  observation: fused_preview
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
    reward: {road_holding: 0.1, effort: 0.3}
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
  learning_rate: lin_0.0003
  buffer_size: 200000
  batch_size: 1024
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  policy_kwargs: {net_arch: {pi: [], qf: [64, 64]}}
  eval_freq: 2500
  eval_episodes: 16
  checkpoint_freq: 50000

# The same agent as a residual on fused-preview (action: fused_preview_residual, the
# ideal-sensor preview LQR on the fused preview: the certainty-equivalent controller of the
# filter's model). Residual recipe of QuarterCarPreview-v0-comfort-residual: output x 0.03
# (+-45 N), zero-initialised output layer (the untrained agent is fused-preview), critic alone
# for the first 20k steps, observation statistics frozen after the 5k warm-up, [64, 64] actor,
# learning rate lin_3e-5.
QuarterCarPreview-v0-comfort-fused-residual:
  env: suspension_gym/QuarterCarPreview-v0
  n_timesteps: 50000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  normalize_until: 5000
  observation: fused_preview
  action: fused_preview_residual
  residual_scale: 0.03
  critic_burn_in: 20000
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
    reward: {road_holding: 0.1, effort: 0.3}
  train_env_kwargs:
    termination: {travel: penalize}
    reward: {travel: 10.0}
  learning_rate: lin_0.00003
  buffer_size: 100000
  batch_size: 256
  gamma: 0.98
  tau: 0.01
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  ent_coef: auto_0.01
  target_entropy: -3.0
  policy_kwargs: {net_arch: {pi: [64, 64], qf: [64, 64]}}
  eval_freq: 2500
  eval_episodes: 16
  checkpoint_freq: 10000
