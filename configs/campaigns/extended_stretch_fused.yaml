description: >
  The extended stretch campaign as it was before its physical faults were sized in their
  sensors' specifications (issue 27), kept for `make tell`: the paper campaign under the
  stretch profile plus four faults, ten runs each, with the accelerometer and gyro biases
  fused into the published pose (dead-reckoned along the path, as a fusing filter on a real
  IMU can leave them) beside the paper's ACC_Fault, which swings the pose sideways; one
  wheel's encoder scale and LiDAR sector occlusion. Rooms drawn per run. Its runs other than
  the three fused faults' are `extended_stretch.yaml`'s.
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
  - {scenario: accel_bias, runs: 10}
  - {scenario: gyro_bias, runs: 10}
  - {scenario: encoder_scale, runs: 10}
  - {scenario: sector_occlusion, runs: 10}
