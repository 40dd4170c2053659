description: Medium dropout (Table I), OFF 4.0 s then ON 7.0 s, repeated; while ON each beam is lost with p = 0.10.
class: Dropout
runs: 5
duration: 250.0
faults:
  - type: dropout
    probability: 0.10
    schedule: {mode: periodic, interval: 4.0, duration: 7.0}
