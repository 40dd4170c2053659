# Many guesses at a real Stretch: the stretch profile with every uncertain parameter drawn
# per run from a range around its stretch value (domain randomisation: Tobin et al. 2017,
# Peng et al. 2018; reference/worlds.md: randomise what is uncertain, not what is known).
# Each range names its source or says it is an assumption; what a run drew is in its
# metadata (sim_config.drawn) and the run index (issue 29). Fault sizes are drawn by the
# scenarios (configs/campaigns/randomised.yaml), rooms by per-run layouts.
extends: stretch
room:
  random_layout:
    size: [[4.0, 10.0], [5.0, 12.0]]  # m; assumption: 20-120 m^2, wider than stretch's 30-80 m^2
  clutter:
    count: [0, 8]           # assumption: from a bare room to a cluttered one
  people:
    count: [0, 3]           # assumption: an empty room to a busy office
    speed: [0.4, 1.4]       # m/s; assumption: shuffling to street pace (1.2-1.4 m/s)

randomise:
  # RPLIDAR A1M8 (reference/realism.md)
  lidar.noise_std: {uniform: [0.001, 0.006]}        # m; assumption: stretch's 3 mm floor from a third to twice
  lidar.noise_per_m: {uniform: [0.0025, 0.01]}      # datasheet "< 1 % of the distance" read as a 4-sigma to a 1-sigma bound
  lidar.bias_std: {uniform: [0.0, 0.015]}           # m; assumption: a perfect unit to three times stretch's 5 mm
  lidar.azimuth_std: {uniform: [0.001, 0.005]}      # rad; boost mode's 0.2 deg bins to the datasheet's 1 deg resolution, / sqrt(12)
  lidar.speckle_probability: {uniform: [0.0, 0.002]}  # per beam; assumption: none to four a scan
  lidar.mixed_pixels.probability: {uniform: [0.2, 0.8]}  # assumption around stretch's 0.5
  lidar.mixed_pixels.width: {integers: [1, 3]}      # raw beams; assumption: a spot of 0.2-0.6 deg
  lidar.returns.white_range: {uniform: [14.0, 28.0]}  # m; assumption: 50 % point past the datasheet's reliable 12 m, up to the A3's 25 m on white
  lidar.returns.softness: {uniform: [0.1, 0.4]}     # assumption: a sharp to a soft detection edge
  room.materials.white_paint.reflectivity: {uniform: [0.75, 0.92]}  # assumption: matte white paints
  room.materials.beige_paint.reflectivity: {uniform: [0.45, 0.75]}  # assumption: tinted paints
  room.materials.light_wood.reflectivity: {uniform: [0.35, 0.65]}   # assumption: light to mid woods
  room.materials.dark_fabric.reflectivity: {uniform: [0.05, 0.25]}  # assumption: around the A3's black-target figure (0.14)
  room.materials.shiny_metal.reflectivity: {uniform: [0.02, 0.1]}   # assumption
  room.materials.clothing.reflectivity: {uniform: [0.15, 0.6]}      # assumption: dark to light clothes
  # Wheel odometry (Borenstein & Feng 1996, UMBmark)
  odometry.wheel_ratio_std: {uniform: [0.001, 0.005]}     # E_d - 1; assumption around stretch's 0.002
  odometry.wheelbase_ratio_std: {uniform: [0.005, 0.02]}  # E_b - 1; assumption around stretch's 0.01
  odometry.slip_std: {uniform: [0.005, 0.03]}             # assumption: a hard floor to a rug
  # IMU: FXOS8700CQ + FXAS21002C (stretch_firmware hello_pimu)
  imu.acc_noise_std: {uniform: [0.0087, 0.0247]}   # m/s^2; 126 ug/sqrt(Hz) over 50-400 Hz bandwidth (assumption: the ODR is not in the stored text)
  imu.gyro_noise_std: {uniform: [0.0025, 0.0049]}  # rad/s; 25 mdps/sqrt(Hz) over 32-128 Hz bandwidth (assumption, likewise)
  imu.acc_bias_std: {uniform: [0.02, 0.1]}         # m/s^2; assumption: a good to a poor calibration
  imu.gyro_bias_std: {uniform: [0.0027, 0.0108]}   # rad/s; assumption: 5-20 % of the FXAS21002C's 3.1 dps offset left
  # AMCL and navigation as other robots tune them
  amcl.alphas: {scale: [0.5, 2.0]}                 # assumption: nav2's 0.2 each, halved to doubled
  amcl.max_particles: {integers: [1000, 3000]}     # assumption around nav2's 2000
  navigation.max_linear: {uniform: [0.15, 0.3]}    # m/s; assumption: a cautious to a fast Stretch (stretch_nav2: 0.26)
  navigation.max_angular: {uniform: [0.6, 1.2]}    # rad/s; assumption around stretch_nav2's 1.0
