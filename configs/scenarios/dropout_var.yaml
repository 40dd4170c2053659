description: Periodic dropout (OFF 4 s, ON 10 s) with p drawn per run, uniform in [0.05, 0.5].
class: Dropout
runs: 6
duration: 250.0
faults:
  - type: dropout
    probability: {uniform: [0.05, 0.5]}
    schedule: {mode: periodic, interval: 4.0, duration: 10.0}
