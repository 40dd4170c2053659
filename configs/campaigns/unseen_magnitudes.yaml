description: >
  A shifted test set: every fault at magnitudes drawn per run between and beyond the paper's
  (offset 0.02-0.35 m against 0.20; noise sigma 0.01-0.10 m against 0.056; dropout p 0.05-0.5
  against 0.07, 0.10 and 1.0; beam loss 1-10 % against 2, 4 and 6; drift 2e-5-2e-4 m/s^2
  against 8.7e-5), in the paper's room (fixed layout) so only the magnitude shifts, from a
  campaign seed (4000) no training campaign uses. Its run files carry each run's magnitude.
seed: 4000
layout: fixed
duration: 250.0
scenarios:
  - {scenario: normal, runs: 6}
  - {scenario: gaussian_noise_var, runs: 8}
  - {scenario: radial_offset_unseen, runs: 10}
  - {scenario: dropout_var, runs: 8}
  - {scenario: beam_loss_var, runs: 8}
  - {scenario: imu_drift_var, runs: 8}
