description: Gaussian noise with sigma drawn per run, uniform in [0.01, 0.10] m.
class: G_Noise
runs: 6
duration: 250.0
faults:
  - type: gaussian_noise
    sigma: {uniform: [0.01, 0.10]}
