description: Tiny - the six classes, four short runs each, for CI and `make demo`.
seed: 0
layout: fixed
duration: 40.0
scenarios:
  - {scenario: normal, runs: 4}
  - {scenario: gaussian_noise, runs: 4}
  - {scenario: radial_offset_20cm, runs: 4}
  - {scenario: dropout_high, runs: 4}
  - {scenario: beam_loss_medium, runs: 4}
  - {scenario: imu_drift, runs: 4}
