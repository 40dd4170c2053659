description: >
  Every scenario of the paper (section IV, Tables I-II) with 250 s runs: 66 runs x 2501 samples
  = 165,066 samples at 10 Hz (the paper: 165,052), classes in the proportions of the
  predecessor's run counts (Normal 10, ACC 10, offset 12, dropout 4 x 5, beam loss 3 x 4, noise
  about 12), scaled to 66 runs.
seed: 0
layout: fixed
duration: 250.0
scenarios:
  - {scenario: normal, runs: 9}
  - {scenario: gaussian_noise, runs: 10}
  - {scenario: radial_offset_20cm, runs: 10}
  - {scenario: dropout_low, runs: 4}
  - {scenario: dropout_medium, runs: 4}
  - {scenario: dropout_high, runs: 4}
  - {scenario: dropout_full, runs: 4}
  - {scenario: beam_loss_low, runs: 4}
  - {scenario: beam_loss_medium, runs: 4}
  - {scenario: beam_loss_high, runs: 4}
  - {scenario: imu_drift, runs: 9}
