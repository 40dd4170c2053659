description: Low beam loss (Table II), a block of 2.0 % (40 of 2000 raw beams) lost, moved every 2-5 scans.
class: Beam_Loss
runs: 4
duration: 250.0
faults:
  - type: beam_loss
    percent: 2.0
    hold_scans: [2, 5]  # scans a lost block is kept, uniform inclusive: the predecessor's 1 + randint(1, 4) (reference/predecessor.md)
