description: >
  Table V: the 10, 5 and 2.5 cm radial offsets, each with the paper's other classes. The
  shared scenarios use the paper campaign's seed and run counts, so simulating both campaigns
  into one folder reuses those runs instead of repeating them.
seed: 0
layout: fixed
duration: 250.0
scenarios:
  - {scenario: normal, runs: 10}
  - {scenario: gaussian_noise, runs: 10}
  - {scenario: radial_offset_10cm, runs: 10}
  - {scenario: radial_offset_5cm, runs: 10}
  - {scenario: radial_offset_2p5cm, runs: 10}
  - {scenario: dropout_low, runs: 4}
  - {scenario: dropout_medium, runs: 4}
  - {scenario: dropout_high, runs: 4}
  - {scenario: dropout_full, runs: 4}
  - {scenario: beam_loss_low, runs: 4}
  - {scenario: beam_loss_medium, runs: 4}
  - {scenario: beam_loss_high, runs: 4}
  - {scenario: imu_drift, runs: 10}
