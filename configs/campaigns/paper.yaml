description: >
  Every scenario of the paper (section IV, Tables I-II) with 250 s runs: 68 runs of up to 2501
  samples at 10 Hz, at least 165,052 samples (the paper's count) even when a few drifted runs
  end early as stuck; classes in about the proportions of the predecessor's run counts (Normal
  10, ACC 10, offset 12, dropout 4 x 5, beam loss 3 x 4, noise about 12).
seed: 0
layout: fixed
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
