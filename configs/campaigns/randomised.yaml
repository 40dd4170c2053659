description: >
  Training data for a diagnoser meant for a real robot (issue 29): the extended stretch
  campaign's ten classes under the randomised profile, where every run draws its LiDAR,
  materials, odometry, IMU, AMCL and navigation parameters from ranges around the stretch
  values (configs/profiles/randomised.yaml) in a room drawn per run, and every fault its size:
  the paper's five across their ranges (offset 2-20 cm, noise sigma 1-10 cm, dropout p
  0.05-0.5 beside the paper's four schedules, beam loss 1-10 %, drift 2e-5-2e-4 m/s^2), the
  physical three from 3x to 10x their sensors' specification with a mid-run onset (t = 100 s)
  and at 3x and 10x from the start, sector occlusion 17-52 deg. Campaign seed 10000, which no
  other campaign uses; randomised_fresh.yaml (seed 11000) draws its test worlds.
seed: 10000
profile: randomised
layout: per_run
duration: 250.0
scenarios:
  - {scenario: normal, runs: 12}
  - {scenario: gaussian_noise_var, runs: 10}
  - {scenario: radial_offset_var, runs: 10}
  - {scenario: dropout_var, runs: 4}
  - {scenario: dropout_low, runs: 3}
  - {scenario: dropout_medium, runs: 3}
  - {scenario: dropout_high, runs: 3}
  - {scenario: dropout_full, runs: 3}
  - {scenario: beam_loss_var, runs: 10}
  - {scenario: imu_drift_var, runs: 10}
  - {scenario: accel_bias_var_onset, runs: 6}
  - {scenario: accel_bias_3x, runs: 2}
  - {scenario: accel_bias_10x, runs: 2}
  - {scenario: gyro_bias_var_onset, runs: 6}
  - {scenario: gyro_bias_3x, runs: 2}
  - {scenario: gyro_bias_10x, runs: 2}
  - {scenario: encoder_scale_var_onset, runs: 6}
  - {scenario: encoder_scale_3x, runs: 2}
  - {scenario: encoder_scale_10x, runs: 2}
  - {scenario: sector_occlusion, runs: 10}
