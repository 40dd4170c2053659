# Sliding windows over each run (DESIGN section 5), read by `fdd features` and `fdd train`.
window:
  size: 60        # samples (6 s at 10 Hz), the paper's
  stride: 30      # samples: half-overlapping windows, the paper's
  policy: pure    # pure: drop windows whose samples do not share one label (the paper's) | last: keep all, the last sample's label | majority: keep all, the most frequent label | fault_active: as last, each fault counted over its whole scheduled span (docs/protocol.md)
