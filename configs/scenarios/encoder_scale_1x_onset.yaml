description: "The right wheel's encoder reads its distance long in the published odometry, 1x the sensor's specification (0.002), from t = 100 s (samples before the onset are Normal)."
class: Encoder_Scale
runs: 4
duration: 250.0
faults:
  - type: encoder_scale
    scale: 0.002  # 1 x 0.002: the stretch profile's odometry.wheel_ratio_std (UMBmark-scale wheel diameter mismatch)
    onset: 100.0
