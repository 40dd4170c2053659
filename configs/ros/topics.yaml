# Topic and frame names of a bag, for `fdd export` and `fdd import` (`--topics FILE` gives
# another). The defaults are Hello Robot Stretch's under stretch_ros2 (reference/ros_interop.md):
# a bag recorded on a Stretch imports as it is, and an exported run looks like one.
topics:
  scan: /scan_filtered          # sensor_msgs/LaserScan, frame laser: what the diagnoser reads, the
                                # output of Stretch's laser filter chain (stretch_core
                                # laser_filter_params.yaml: the mast's sector removed), which
                                # stretch_nav2's costmaps read
  scan_raw: /scan               # the RPLIDAR driver's own scan (AMCL's on Stretch); read when a
                                # bag has no filtered scan, as most robots' bags have not
  odom: /odom                   # nav_msgs/Odometry: the published, possibly faulty odometry
  tf: /tf                       # odom -> base_link and AMCL's map -> odom
  tf_static: /tf_static         # base_link -> laser, latched
  amcl_pose: /amcl_pose         # geometry_msgs/PoseWithCovarianceStamped, on every filter update
  imu: /imu_mobile_base         # sensor_msgs/Imu of the base (Stretch's name; the issue's /imu)
  cmd_vel: /stretch/cmd_vel     # geometry_msgs/Twist: what Stretch's driver reads (stretch_ros2 humble:
                                # stretch_driver.launch.py and stretch_nav2 remap cmd_vel to it)
  joint_states: /joint_states   # sensor_msgs/JointState: the wheel rates
  map: /map                     # nav_msgs/OccupancyGrid, latched
  # What only fdd publishes: its filter and navigator internals, the truth and the labels.
  filter_state: /fdd/filter_state   # fdd_msgs/FilterState
  nav_state: /fdd/nav_state         # fdd_msgs/NavState
  ground_truth: /fdd/ground_truth   # nav_msgs/Odometry, map -> base_link as simulated
  wheel_odom: /fdd/wheel_odom       # nav_msgs/Odometry, the fault-free wheel odometry
  collision: /fdd/collision         # std_msgs/Bool
  label: /fdd/label                 # std_msgs/String: JSON label, labels, fault_active, fault_magnitude
  run: /fdd/run                     # std_msgs/String, latched: the run's metadata as JSON
  # What `fdd diagnose --bag-out` adds: its alarms, as diagnostic_updater publishes a robot's.
  diagnostics: /diagnostics         # diagnostic_msgs/DiagnosticArray, one status per sensor
frames:
  map: map
  odom: odom
  base: base_link
  laser: laser
  imu: imu_mobile_base
wheels: [joint_left_wheel, joint_right_wheel]   # Stretch's URDF joint names, in JointState.name
# A bag fdd did not write (`fdd import`, `fdd diagnose`; `--profile` overrides):
profile: stretch          # its scans are resampled to this profile's beam layout and scan rate
occupied_threshold: 65    # /map cells at or above are walls: map_server's occupied_thresh 0.65
start_time: "2026-01-01T00:00:00Z" # fdd export's clock at a run's start (--start-time overrides):
                                   # not 0, which Foxglove shows as 1970, rclcpp's clock takes for
                                   # "not started" and tf2 for "the latest transform"
