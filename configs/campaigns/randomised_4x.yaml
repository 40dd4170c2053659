description: >
  randomised.yaml with four times the runs (432; its 108 are the first of each scenario's):
  the same scenarios, ranges and campaign seed, for a diagnoser that has seen more worlds
  (`make randomised RAND_CAMPAIGN=randomised_4x RAND=randomised4x-grouped`; README "One
  diagnoser for many worlds").
seed: 10000
profile: randomised
layout: per_run
duration: 250.0
scenarios:
  - {scenario: normal, runs: 48}
  - {scenario: gaussian_noise_var, runs: 40}
  - {scenario: radial_offset_var, runs: 40}
  - {scenario: dropout_var, runs: 16}
  - {scenario: dropout_low, runs: 12}
  - {scenario: dropout_medium, runs: 12}
  - {scenario: dropout_high, runs: 12}
  - {scenario: dropout_full, runs: 12}
  - {scenario: beam_loss_var, runs: 40}
  - {scenario: imu_drift_var, runs: 40}
  - {scenario: accel_bias_var_onset, runs: 24}
  - {scenario: accel_bias_3x, runs: 8}
  - {scenario: accel_bias_10x, runs: 8}
  - {scenario: gyro_bias_var_onset, runs: 24}
  - {scenario: gyro_bias_3x, runs: 8}
  - {scenario: gyro_bias_10x, runs: 8}
  - {scenario: encoder_scale_var_onset, runs: 24}
  - {scenario: encoder_scale_3x, runs: 8}
  - {scenario: encoder_scale_10x, runs: 8}
  - {scenario: sector_occlusion, runs: 40}
