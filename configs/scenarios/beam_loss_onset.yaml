description: Medium beam loss (4.0 %, Table II) starting at t = 100 s; samples before the onset are Normal.
class: Beam_Loss
runs: 6
duration: 250.0
faults:
  - type: beam_loss
    percent: 4.0
    onset: 100.0
    hold_scans: [2, 5]  # scans a lost block is kept, uniform inclusive: the predecessor's 1 + randint(1, 4) (reference/predecessor.md)
