description: Full dropout (Table I), OFF 10.0 s then ON 5.0 s, repeated; while ON each beam is lost with p = 1.0.
class: Dropout
runs: 5
duration: 250.0
faults:
  - type: dropout
    probability: 1.0
    schedule: {mode: periodic, interval: 10.0, duration: 5.0}
