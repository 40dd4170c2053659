description: "An accelerometer bias along base_link x in the IMU's readings only (not fused), drawn per run from 3x to 10x the sensor's specification (0.15-0.5 m/s^2), from t = 100 s (samples before the onset are Normal)."
class: Accel_Bias
runs: 6
duration: 250.0
faults:
  - type: accel_bias
    bias: {uniform: [0.15, 0.5]}  # m/s^2; 3-10 x 0.05 m/s^2, the stretch profile's imu.acc_bias_std
    fused: false
    onset: 100.0
