description: The paper's Gaussian noise (sigma 0.056 m) starting at t = 100 s; samples before the onset are Normal.
class: G_Noise
runs: 6
duration: 250.0
faults:
  - type: gaussian_noise
    sigma: 0.056
    onset: 100.0
