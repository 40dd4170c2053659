description: >
  The in-distribution test set the paper campaign's 14 held-out runs are too few for: the
  paper's scenarios in the paper's room (fixed layout, ideal profile), from a campaign seed
  (3000) no training campaign uses, with 10 or more runs per class (Normal, noise, offset and
  drift 10 each, dropout 3 per level, beam loss 4 per level), so per-class intervals are not
  decided by two runs.
seed: 3000
layout: fixed
duration: 250.0
scenarios:
  - {scenario: normal, runs: 10}
  - {scenario: gaussian_noise, runs: 10}
  - {scenario: radial_offset_20cm, runs: 10}
  - {scenario: dropout_low, runs: 3}
  - {scenario: dropout_medium, runs: 3}
  - {scenario: dropout_high, runs: 3}
  - {scenario: dropout_full, runs: 3}
  - {scenario: beam_loss_low, runs: 4}
  - {scenario: beam_loss_medium, runs: 4}
  - {scenario: beam_loss_high, runs: 4}
  - {scenario: imu_drift, runs: 10}
