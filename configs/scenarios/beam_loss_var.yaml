description: Beam loss with the lost block drawn per run, uniform in [1, 10] % of the raw beams.
class: Beam_Loss
runs: 6
duration: 250.0
faults:
  - type: beam_loss
    percent: {uniform: [1.0, 10.0]}
