description: "An accelerometer bias along base_link x in the IMU's readings only (not fused: Stretch's driver publishes the wheels' odometry alone), 3x the sensor's specification (0.15 m/s^2), from t = 100 s (samples before the onset are Normal)."
class: Accel_Bias
runs: 4
duration: 250.0
faults:
  - type: accel_bias
    bias: 0.15  # 3 x 0.05 m/s^2: the stretch profile's imu.acc_bias_std (the FXOS8700CQ's turn-on spread left after calibration)
    fused: false
    onset: 100.0
