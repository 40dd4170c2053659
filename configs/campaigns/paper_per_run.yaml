description: >
  The paper campaign (scenarios, run counts, 250 s, ideal profile, seed 0) with every run in a
  room whose obstacle poses are drawn from its own seed: the training set for a diagnoser that
  must not learn one room.
seed: 0
layout: per_run
duration: 250.0
scenarios:
  - {scenario: normal, runs: 10}
  - {scenario: gaussian_noise, runs: 10}
  - {scenario: radial_offset_20cm, runs: 10}
  - {scenario: dropout_low, runs: 4}
  - {scenario: dropout_medium, runs: 4}
  - {scenario: dropout_high, runs: 4}
  - {scenario: dropout_full, runs: 4}
  - {scenario: beam_loss_low, runs: 4}
  - {scenario: beam_loss_medium, runs: 4}
  - {scenario: beam_loss_high, runs: 4}
  - {scenario: imu_drift, runs: 10}
