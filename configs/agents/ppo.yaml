# PPO hyperparameters keyed by environment id (rl-baselines3-zoo layout); see sac.yaml for
# the run keys and the observation set. PPO profits from many sub-environments of the
# native vector env; it needs more environment steps than SAC/TD3 for the same result.
suspension_gym/QuarterCar-v0:
  n_timesteps: 1000000
  n_envs: 32
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w]
  train_env_kwargs:
    termination: {travel: penalize}
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.5}
  eval_freq: 50000
  eval_episodes: 16
  checkpoint_freq: 200000

# In-wheel-motor car (InWheelQuarterCar-v0 defaults, the seed 003 S400 motor on rubber
# mounts): the full-state observation and training task of the SAC entry (sac.yaml), PPO's
# QuarterCar-v0 algorithm settings. Not tuned on this env; the shipped agent is SAC's.
suspension_gym/InWheelQuarterCar-v0:
  n_timesteps: 1000000
  n_envs: 32
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  env_kwargs:
    observations: [body_acc, wheel_acc, susp_defl, susp_vel, tire_defl, body_vel, body_acc_w, speed]
    full_state: true
  train_env_kwargs:
    termination: {travel: penalize}
    # Class C only: the hidden road class scales the cost-to-go, not the optimal gain.
    road: {iso_classes: [C]}
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.5}
  eval_freq: 50000
  eval_episodes: 16
  checkpoint_freq: 200000
