description: >
  Table V, the 2.5 cm column: the paper campaign with its 20 cm radial offset replaced by
  2.5 cm. Every other scenario has the paper campaign's seed and run count, so simulating
  this campaign into the paper campaign's folder reuses those runs; train with
  `fdd train --campaign` on this file to use only its runs.
seed: 0
layout: fixed
duration: 250.0
scenarios:
  - {scenario: normal, runs: 10}
  - {scenario: gaussian_noise, runs: 10}
  - {scenario: radial_offset_2p5cm, runs: 10}
  - {scenario: dropout_low, runs: 4}
  - {scenario: dropout_medium, runs: 4}
  - {scenario: dropout_high, runs: 4}
  - {scenario: dropout_full, runs: 4}
  - {scenario: beam_loss_low, runs: 4}
  - {scenario: beam_loss_medium, runs: 4}
  - {scenario: beam_loss_high, runs: 4}
  - {scenario: imu_drift, runs: 10}
