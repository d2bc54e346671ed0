# TD3 hyperparameters keyed by environment id (rl-baselines3-zoo layout); see sac.yaml for
# the run keys and the observation set.
suspension_gym/QuarterCar-v0:
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w]
  train_env_kwargs:
    termination: {travel: penalize}
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  action_noise: {type: normal, sigma: 0.1}
  policy_kwargs: {net_arch: [64, 64]}
  eval_freq: 20000
  eval_episodes: 16
  checkpoint_freq: 50000

# In-wheel-motor car (InWheelQuarterCar-v0 defaults, the seed 003 S400 motor on rubber
# mounts): the full-state observation and training task of the SAC entry (sac.yaml), TD3's
# QuarterCar-v0 algorithm settings. Not tuned on this env; the shipped agent is SAC's.
suspension_gym/InWheelQuarterCar-v0:
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
    # Class C only: the hidden road class scales the cost-to-go, not the optimal gain.
    road: {iso_classes: [C]}
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  gamma: 0.98
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  learning_starts: 5000
  action_noise: {type: normal, sigma: 0.1}
  policy_kwargs: {net_arch: [64, 64]}
  eval_freq: 20000
  eval_episodes: 16
  checkpoint_freq: 50000
