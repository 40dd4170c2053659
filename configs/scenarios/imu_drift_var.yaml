description: IMU drift with a drawn per run, uniform in [2e-5, 2e-4] m/s^2.
class: ACC_Fault
runs: 6
duration: 250.0
faults:
  - type: imu_drift
    accel: {uniform: [2.0e-5, 2.0e-4]}
    warmup: 0.2        # s after the onset before the drift starts: the predecessor's launch file (reference/predecessor.md)
