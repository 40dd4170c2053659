description: Beam loss with the lost block drawn per run, uniform in [1, 10] % of the raw beams.
class: Beam_Loss
runs: 6
duration: 250.0
faults:
  - type: beam_loss
    percent: {uniform: [1.0, 10.0]}
    hold_scans: [2, 5]  # scans a lost block is kept, uniform inclusive: the predecessor's 1 + randint(1, 4) (reference/predecessor.md)
