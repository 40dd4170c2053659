description: A 10 cm radial offset present from t = 50 s to t = 150 s only.
class: Lidar_Offset
runs: 6
duration: 250.0
faults:
  - type: radial_offset
    offset: 0.10
    onset: 50.0
    duration: 100.0
