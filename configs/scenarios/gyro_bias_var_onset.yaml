description: "A gyro bias about base_link z in the IMU's readings only (not fused), drawn per run from 3x to 10x the sensor's specification (0.0162-0.054 rad/s), from t = 100 s (samples before the onset are Normal)."
class: Gyro_Bias
runs: 6
duration: 250.0
faults:
  - type: gyro_bias
    bias: {uniform: [0.0162, 0.054]}  # rad/s; 3-10 x 0.0054 rad/s, the stretch profile's imu.gyro_bias_std
    fused: false
    onset: 100.0
