# PPO on QuarterCar-v0: two learning rates x three seeds (6 training runs), each trained
# agent then evaluated against passive on three held-out ISO 8608 roads. The summary
# averages over the seeds of each learning rate (mean, 95 % interval).
#   suspension-gym sweep configs/sweeps/ppo_quarter_seeds.yaml --out sweeps/ppo_quarter_seeds
name: ppo_quarter_seeds
kind: train
search: grid
cpus_per_trial: 1
replicates: [seed]
metrics: [reward, improvement, a_w_rms, tire_load_ratio_rms, wall_time_s]
base:
  algo: ppo
  env: suspension_gym/QuarterCar-v0
  timesteps: 65536
  hyperparams: {n_envs: 16, n_steps: 256, batch_size: 1024, eval_freq: 16384, eval_episodes: 8,
                checkpoint_freq: 16384}
  evaluate: {policies: passive, scenarios: [iso_B_20ms, iso_C_20ms, iso_D_20ms], seeds: 3}
parameters:
  hyperparams.learning_rate: [3.0e-4, 1.0e-3]
  seed: [0, 1, 2]
