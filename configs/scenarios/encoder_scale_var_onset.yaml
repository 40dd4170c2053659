description: "The right wheel's encoder reads its distance long in the published odometry, drawn per run from 3x to 10x the sensor's specification (0.006-0.02), from t = 100 s (samples before the onset are Normal)."
class: Encoder_Scale
runs: 6
duration: 250.0
faults:
  - type: encoder_scale
    scale: {uniform: [0.006, 0.02]}  # 3-10 x 0.002, the stretch profile's odometry.wheel_ratio_std
    onset: 100.0
