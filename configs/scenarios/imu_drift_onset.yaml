description: IMU drift (a = 8.7e-5 m/s^2) starting at t = 60 s; samples before the onset are Normal.
class: ACC_Fault
runs: 6
duration: 250.0
faults:
  - type: imu_drift
    accel: 8.7e-5
    onset: 60.0
    warmup: 0.2        # s after the onset before the drift starts: the predecessor's launch file (reference/predecessor.md)
