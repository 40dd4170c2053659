description: >
  The physical faults at multiples of the sensors' specifications (issue 27): a gyro bias and an
  accelerometer bias in the IMU's readings (Stretch publishes the wheels' odometry, so nothing
  fuses them), and one wheel's encoder scale, each at 1x, 3x and 10x the stretch profile's value
  for the sensor with a mid-run onset (t = 100 s, the realistic case: a unit that was fine), and
  at 3x and 10x from the start, four runs each; with Normal runs and LiDAR sector occlusion.
  Rooms drawn per run. A bias at 1x from the start is inside the units' own turn-on spread,
  a healthy unit by every measure: training on it as a fault teaches the diagnoser to call
  healthy units faulty, so it is scored (physical_inside_spread.yaml), not trained on.
seed: 8000
profile: stretch
layout: per_run
duration: 250.0
scenarios:
  - {scenario: normal, runs: 16}
  - {scenario: gyro_bias_1x_onset, runs: 4}
  - {scenario: gyro_bias_3x_onset, runs: 4}
  - {scenario: gyro_bias_10x_onset, runs: 4}
  - {scenario: gyro_bias_3x, runs: 4}
  - {scenario: gyro_bias_10x, runs: 4}
  - {scenario: accel_bias_1x_onset, runs: 4}
  - {scenario: accel_bias_3x_onset, runs: 4}
  - {scenario: accel_bias_10x_onset, runs: 4}
  - {scenario: accel_bias_3x, runs: 4}
  - {scenario: accel_bias_10x, runs: 4}
  - {scenario: encoder_scale_1x_onset, runs: 4}
  - {scenario: encoder_scale_3x_onset, runs: 4}
  - {scenario: encoder_scale_10x_onset, runs: 4}
  - {scenario: encoder_scale_3x, runs: 4}
  - {scenario: encoder_scale_10x, runs: 4}
  - {scenario: sector_occlusion, runs: 8}
