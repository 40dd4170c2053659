description: Tiny - the six classes, three short runs each, for CI and `make demo`.
seed: 0
layout: fixed
duration: 40.0
scenarios:
  - {scenario: normal, runs: 3}
  - {scenario: gaussian_noise, runs: 3}
  - {scenario: radial_offset_20cm, runs: 3}
  - {scenario: dropout_high, runs: 3}
  - {scenario: beam_loss_medium, runs: 3}
  - {scenario: imu_drift, runs: 3}
