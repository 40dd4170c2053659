description: >
  The physical campaign's faults at 1x the sensors' specifications from the start of the run
  (seed and rooms as configs/campaigns/physical.yaml): a bias inside the units' own turn-on
  spread, which no cross-check can tell from a healthy unit's calibration. Scored by the
  physical diagnoser (`make detectability`) to show it, never trained on.
seed: 8000
profile: stretch
layout: per_run
duration: 250.0
scenarios:
  - {scenario: gyro_bias_1x, runs: 4}
  - {scenario: accel_bias_1x, runs: 4}
  - {scenario: encoder_scale_1x, runs: 4}
