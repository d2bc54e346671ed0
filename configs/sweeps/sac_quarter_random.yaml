# Random search of SAC hyperparameters on QuarterCar-v0: eight draws of the learning rate
# (log-uniform), discount and network width, each with its own training seed.
#   suspension-gym sweep configs/sweeps/sac_quarter_random.yaml --out sweeps/sac_random
name: sac_quarter_random
kind: train
search: random
num_samples: 8
seed: 0
cpus_per_trial: 1
replicates: []
metrics: [reward, improvement, a_w_rms, max_travel]
base:
  algo: sac
  env: suspension_gym/QuarterCar-v0
  timesteps: 50000
  hyperparams: {eval_freq: 10000, eval_episodes: 8}
parameters:
  hyperparams.learning_rate: {loguniform: [1.0e-4, 3.0e-3]}
  hyperparams.gamma: [0.95, 0.98, 0.99]
  hyperparams.policy_kwargs: [{net_arch: [64, 64]}, {net_arch: [256, 256]}]
  seed: {randint: [0, 1000]}
