description: >
  Fresh randomised worlds to test a diagnoser trained on randomised.yaml: the same scenarios
  and ranges, half the runs (dropout's schedules and the from-start physical faults kept at
  their counts), drawn from campaign seed 11000, which no other campaign uses.
seed: 11000
profile: randomised
layout: per_run
duration: 250.0
scenarios:
  - {scenario: normal, runs: 6}
  - {scenario: gaussian_noise_var, runs: 5}
  - {scenario: radial_offset_var, runs: 5}
  - {scenario: dropout_var, runs: 4}
  - {scenario: dropout_low, runs: 3}
  - {scenario: dropout_medium, runs: 3}
  - {scenario: dropout_high, runs: 3}
  - {scenario: dropout_full, runs: 3}
  - {scenario: beam_loss_var, runs: 5}
  - {scenario: imu_drift_var, runs: 5}
  - {scenario: accel_bias_var_onset, runs: 3}
  - {scenario: accel_bias_3x, runs: 2}
  - {scenario: accel_bias_10x, runs: 2}
  - {scenario: gyro_bias_var_onset, runs: 3}
  - {scenario: gyro_bias_3x, runs: 2}
  - {scenario: gyro_bias_10x, runs: 2}
  - {scenario: encoder_scale_var_onset, runs: 3}
  - {scenario: encoder_scale_3x, runs: 2}
  - {scenario: encoder_scale_10x, runs: 2}
  - {scenario: sector_occlusion, runs: 5}
