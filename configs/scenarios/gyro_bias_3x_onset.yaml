description: "A gyro bias about base_link z in the IMU's readings only (not fused: Stretch's driver publishes the wheels' odometry alone), 3x the sensor's specification (0.0162 rad/s), from t = 100 s (samples before the onset are Normal)."
class: Gyro_Bias
runs: 4
duration: 250.0
faults:
  - type: gyro_bias
    bias: 0.0162  # 3 x 0.0054 rad/s: the stretch profile's imu.gyro_bias_std (the FXAS21002C's turn-on spread left after calibration)
    fused: false
    onset: 100.0
