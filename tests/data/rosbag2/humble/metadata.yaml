# A Humble `ros2 bag record` metadata.yaml (rosbag2 humble branch: BagMetadata version 5 and
# rosbag2_storage's metadata_io.cpp encoder, fields in its order; topic entries transcribed
# from its test resources rosbag2_py/test/resources/convert_a and talker). Read by
# tests/ros/test_bag_layout.py: fdd's Humble bags must have this shape.
rosbag2_bagfile_information:
  version: 5
  storage_identifier: mcap
  duration:
    nanoseconds: 4531096768
  starting_time:
    nanoseconds_since_epoch: 1585866235112411371
  message_count: 20
  topics_with_message_count:
    - topic_metadata:
        name: /topic
        type: std_msgs/msg/String
        serialization_format: cdr
        offered_qos_profiles: "- history: 1\n  depth: 1\n  reliability: 1\n  durability: 1\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n  avoid_ros_namespace_conventions: false"
      message_count: 10
    - topic_metadata:
        name: /rosout
        type: rcl_interfaces/msg/Log
        serialization_format: cdr
        offered_qos_profiles: "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 1\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 10\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false"
      message_count: 10
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - talker_0.mcap
  files:
    - path: talker_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1585866235112411371
      duration:
        nanoseconds: 4531096768
      message_count: 20
