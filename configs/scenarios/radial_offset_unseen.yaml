description: Radial offset with d0 drawn per run, uniform in [0.02, 0.35] m, below and beyond the paper's 0.20 m (a shifted test set).
class: Lidar_Offset
runs: 6
duration: 250.0
faults:
  - type: radial_offset
    offset: {uniform: [0.02, 0.35]}
