description: LiDAR radial offset d0 = 2.5 cm, r + d0 cos(theta) (paper section IV and Table V).
class: Lidar_Offset
runs: 12
duration: 250.0
faults:
  - type: radial_offset
    offset: 0.025
