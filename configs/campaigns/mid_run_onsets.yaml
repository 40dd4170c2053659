description: >
  A shifted test set: the paper's faults at the paper's magnitudes, starting in the middle of a
  run (t = 100 s; the drift at 60 s) after a Normal start, in the paper's room, from a campaign
  seed (5000) no training campaign uses. Scored over every window (`--policy last`, a
  window labelled by its last sample), with a detection delay per fault episode.
seed: 5000
layout: fixed
duration: 250.0
scenarios:
  - {scenario: gaussian_noise_onset, runs: 6}
  - {scenario: radial_offset_onset, runs: 6}
  - {scenario: beam_loss_onset, runs: 6}
  - {scenario: imu_drift_onset, runs: 6}
