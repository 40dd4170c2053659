description: >
  Training data for the fault-size regressors (fdd.learn.magnitude): every fault with its size
  drawn per run (offset 0.02-0.35 m, noise sigma 0.01-0.10 m, dropout p 0.05-0.5, beam loss
  1-10 %, drift 2e-5-2e-4 m/s^2) in the paper's room (ideal profile), 12 runs each beside 8
  Normal, from a campaign seed (6000) no other campaign uses; unseen_magnitudes.yaml (seed 4000)
  is its test set.
seed: 6000
layout: fixed
duration: 250.0
scenarios:
  - {scenario: normal, runs: 8}
  - {scenario: gaussian_noise_var, runs: 12}
  - {scenario: radial_offset_unseen, runs: 12}
  - {scenario: dropout_var, runs: 12}
  - {scenario: beam_loss_var, runs: 12}
  - {scenario: imu_drift_var, runs: 12}
