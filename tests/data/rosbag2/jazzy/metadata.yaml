# A Jazzy `ros2 bag record` metadata.yaml (rosbag2 jazzy branch: BagMetadata version 9, the
# encoder of rosbag2_storage/yaml.hpp in its field order, QoS maps with rmw's policy names as
# qos.cpp writes them from version 9 and README's "Overriding QoS Profiles" shows them).
# Read by tests/ros/test_bag_layout.py: fdd's Jazzy bags must have this shape.
rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 70653944
  starting_time:
    nanoseconds_since_epoch: 1699345836270074454
  message_count: 10
  topics_with_message_count:
    - topic_metadata:
        name: /test_topic1
        type: test_msgs/msg/Strings
        serialization_format: cdr
        offered_qos_profiles:
          - history: keep_last
            depth: 10
            reliability: reliable
            durability: volatile
            deadline:
              sec: 0
              nsec: 0
            lifespan:
              sec: 0
              nsec: 0
            liveliness: automatic
            liveliness_lease_duration:
              sec: 0
              nsec: 0
            avoid_ros_namespace_conventions: false
        type_description_hash: RIHS01_eee55533636293ac7c94c62432eedb5777eb849847d2a17b4dcead8c4a20ab32
      message_count: 10
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - bag_0.mcap
  files:
    - path: bag_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1699345836270074454
      duration:
        nanoseconds: 70653944
      message_count: 10
  custom_data: ~
  ros_distro: jazzy
