# The blind diagnosis benchmark repeated over five seeds (different hidden effects, roads
# and noise), for two log lengths: the summary gives the accuracy's mean and 95 % interval
# over the seeds of each length.
#   suspension-gym sweep configs/sweeps/diagnosis_seeds.yaml --out sweeps/diagnosis
name: diagnosis_seeds
kind: diagnose-benchmark
search: grid
replicates: [seed]
metrics: [exact_set_accuracy, median_parameter_error, seconds_median]
base:
  cases: 8
parameters:
  duration: [20.0, 40.0]
  seed: [0, 1, 2, 3, 4]
