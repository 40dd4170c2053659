# Sliding windows over each run (DESIGN section 5), read by `fdd features` and `fdd train`.
window:
  size: 60        # samples (6 s at 10 Hz), the paper's
  stride: 30      # samples: half-overlapping windows, the paper's
  policy: fault_active  # fault_active: every window, labelled by its last sample with each fault counted over its whole scheduled span (the only policy whose alarms keep an intermittent fault one alarm of its class: docs/protocol.md) | pure: drop windows whose samples do not share one label (the paper's; make paper passes it) | last: every window, the last sample's label | majority: every window, its most frequent label
