"""ROS 2 without ROS: runs written as rosbag2 files and recorded bags read into runs."""
