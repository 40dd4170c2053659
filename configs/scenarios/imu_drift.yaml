description: IMU-induced pose drift, 0.5 a t^2 along the heading with a = 8.7e-5 m/s^2, on odom -> base_link (paper section IV).
class: ACC_Fault
runs: 10
duration: 250.0
faults:
  - type: imu_drift
    accel: 8.7e-5
    warmup: 0.2        # s after the onset before the drift starts: the predecessor's launch file (reference/predecessor.md)
