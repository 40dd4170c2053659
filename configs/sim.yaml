# fdd simulation defaults: one place for every number of the simulated robot and its room.
# Units: metres, radians, seconds, Hz. Sources are in assets/stretch_mjcf/README.md and docs/.

physics:
  timestep: 0.005          # s; implicitfast integrator (see assets/stretch_mjcf/README.md)

rates:                      # each must be a whole number of physics steps
  encoder_hz: 50            # wheel encoders and odometry
  control_hz: 20            # body commands (nav2 controller_frequency on Stretch)
  lidar_hz: 10              # RPLIDAR A1 maximum scan rate (5.5 Hz typical)

robot:
  mjcf: stretch_base.xml    # file in assets/stretch_mjcf/
  max_wheel_speed: 0.3      # m/s per wheel (stretch_body base max)
  max_wheel_accel: 0.3      # m/s^2 per wheel (stretch_body base max)

room:
  size: [6.0, 8.0]          # interior x, y extent; walls' inner faces at +-size/2
  wall_thickness: 0.1
  wall_height: 1.0
  obstacle_height: 0.8
  start_pose: [0.0, 0.0, 0.0]   # x, y, yaw of base_link in the world (= map) frame
  layout_seed: null         # null: the default layout below; an integer: obstacle poses drawn from it
  obstacles:                # the default layout; `size` is the full footprint of a box
    - {shape: box, size: [0.6, 0.8], pos: [1.5, 2.0], yaw: 0.0}
    - {shape: box, size: [1.0, 0.5], pos: [-1.5, -1.5], yaw: 0.5235987756}
    - {shape: cylinder, radius: 0.3, pos: [1.0, -2.0]}
  random_layout:
    clearance: 0.6          # minimum gap between obstacles and from obstacles to walls
    start_clearance: 0.6    # minimum gap between an obstacle and the start position
    max_tries: 2000         # draws before a layout is declared impossible

map:
  resolution: 0.05          # occupancy grid cell size

lidar:
  n_beams: 2000             # raw beams over 360 deg, cast with one mj_multiRay
  n_logged: 350             # beams kept in the dataset (340 reproduces the predecessor's logs)
  range_min: 0.15           # RPLIDAR A1 datasheet
  range_max: 12.0           # RPLIDAR A1 datasheet
  r_inf: 20.0               # stored for no return, below range_min and dropped beams, every class alike
  noise_std: 0.01           # baseline range noise; 0.001 reproduces the Gazebo model

imu:
  acc_noise_std: 0.02       # m/s^2 per axis
  gyro_noise_std: 0.002     # rad/s per axis

preview:                    # the reactive wander drive behind `fdd preview`
  speed: 0.2                # m/s cruise
  turn_rate: 0.8            # rad/s when turning away from an obstacle
  safe_distance: 0.7        # m; closer than this ahead and the robot turns in place
  front_half_angle: 0.6     # rad; half-width of the sector watched ahead
  open_range: 3.0           # m; ranges are capped here when judging which side is more open
