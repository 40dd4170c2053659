description: Compound, the paper's future work - a 10 cm radial offset with IMU drift (a = 8.7e-5 m/s^2) from t = 0; label Lidar_Offset, labels both.
class: Lidar_Offset
runs: 6
duration: 250.0
faults:
  - type: radial_offset
    offset: 0.10
  - type: imu_drift
    accel: 8.7e-5
    warmup: 0.2        # s after the onset before the drift starts: the predecessor's launch file (reference/predecessor.md)
