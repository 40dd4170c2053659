description: >
  The paper campaign under the stretch profile plus the four physical faults, ten runs each: a
  real Stretch's LiDAR, odometry, IMU and collision monitor, unmapped clutter and people, and
  a room layout drawn per run (size, obstacles, materials). The gyro bias and accelerometer
  bias (in the IMU's readings) and one wheel's encoder scale are sized in their sensors'
  specifications as `physical.yaml` has them: 3x and 10x, with a mid-run onset (t = 100 s,
  three runs each) and from the start (two each); LiDAR sector occlusion from the start. No
  bias of 1x from the start: it is inside the units' own turn-on spread, a healthy unit by
  every measure (issue 27).
seed: 0
profile: stretch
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
  - {scenario: accel_bias_3x_onset, runs: 3}
  - {scenario: accel_bias_10x_onset, runs: 3}
  - {scenario: accel_bias_3x, runs: 2}
  - {scenario: accel_bias_10x, runs: 2}
  - {scenario: gyro_bias_3x_onset, runs: 3}
  - {scenario: gyro_bias_10x_onset, runs: 3}
  - {scenario: gyro_bias_3x, runs: 2}
  - {scenario: gyro_bias_10x, runs: 2}
  - {scenario: encoder_scale_3x_onset, runs: 3}
  - {scenario: encoder_scale_10x_onset, runs: 3}
  - {scenario: encoder_scale_3x, runs: 2}
  - {scenario: encoder_scale_10x, runs: 2}
  - {scenario: sector_occlusion, runs: 10}
