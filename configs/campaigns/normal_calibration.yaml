description: >
  Four hours of Normal driving for the alarm threshold, a training set (`fdd train
  --alarm-data`): sixteen 15-minute Normal runs, each in a room drawn from its own seed, from a
  campaign seed (7000) no test set uses. The training campaign's Normal runs are too few to
  set a rate of 1 false alarm per hour (the paper campaign's training part holds half an
  hour, where the budget allows no alarm at all); these hours set it, scored by the final
  model, which never saw them. Profile as the training campaign's (`--profile stretch`).
seed: 7000
layout: per_run
duration: 900.0
scenarios:
  - {scenario: normal, runs: 16}
