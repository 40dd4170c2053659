description: LiDAR Gaussian noise, sigma 0.056 m on every beam of every scan (paper section IV).
class: G_Noise
runs: 12
duration: 250.0
faults:
  - type: gaussian_noise
    sigma: 0.056
