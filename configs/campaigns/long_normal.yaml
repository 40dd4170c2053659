description: >
  Four hours of Normal for the false-alarm rate (ideal profile; `--profile stretch` for the
  realistic one): sixteen 15-minute Normal runs, each in a room drawn from its own seed, from a
  campaign seed (2000) no training campaign uses. With no alarm in 4 h the rule of three bounds
  the rate at 0.75 per hour, so a budget of 1 per hour is measurable.
seed: 2000
layout: per_run
duration: 900.0
scenarios:
  - {scenario: normal, runs: 16}
