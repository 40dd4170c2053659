description: Low dropout (Table I), OFF 1.0 s then ON 5.0 s, repeated; while ON each beam is lost with p = 0.07.
class: Dropout
runs: 5
duration: 250.0
faults:
  - type: dropout
    probability: 0.07
    schedule: {mode: periodic, interval: 1.0, duration: 5.0}
