description: The paper's 20 cm radial offset starting at t = 100 s; samples before the onset are Normal.
class: Lidar_Offset
runs: 6
duration: 250.0
faults:
  - type: radial_offset
    offset: 0.20
    onset: 100.0
