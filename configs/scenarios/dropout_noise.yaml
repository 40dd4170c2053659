description: Compound - medium dropout (OFF 4 s, ON 7 s, p = 0.10) over Gaussian noise (sigma 0.056 m); label Dropout while a dropout is ON, else G_Noise.
class: Dropout
runs: 6
duration: 250.0
faults:
  - type: dropout
    probability: 0.10
    schedule: {mode: periodic, interval: 4.0, duration: 7.0}
  - type: gaussian_noise
    sigma: 0.056
