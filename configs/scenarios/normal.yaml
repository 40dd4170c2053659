description: No fault (paper class Normal).
class: Normal
runs: 10
duration: 250.0
faults: []
