# The baselines on the standard suite's random roads, one trial per (vehicle, road class):
# every trial is a `suspension-gym evaluate` directory (results.json, results.md); the
# summary shows each policy's metrics, averaged over the trial's speeds and seeds.
#   suspension-gym sweep configs/sweeps/baselines_scenarios.yaml --out sweeps/baselines
name: baselines_scenarios
kind: evaluate
search: grid
replicates: []
metrics: [reward, a_w_rms, tire_load_rms]
base:
  policies: passive,lqr
  seeds: 5
parameters:
  env: [suspension_gym/QuarterCar-v0, suspension_gym/HalfCar-v0]
  scenarios: ["iso_B_10ms,iso_B_20ms,iso_B_30ms", "iso_C_10ms,iso_C_20ms,iso_C_30ms",
              "iso_D_10ms,iso_D_20ms,iso_D_30ms"]
