# A laser no diagnoser trains on (issue 29, "worlds never trained on"): the stretch profile
# with the RPLIDAR A1M8 replaced by a Hokuyo UST-10LX, a time-of-flight scanner of another
# beam count, field of view and rate. Its scans are cast and modelled on its own 1,081 beams
# and resampled by angle onto the dataset's 350 logged beams, as `fdd import` resamples a
# bag's (r_inf and REP 117 INVALID where it has no beam: the blind 90 deg behind the robot).
# Datasheet values from reference/worlds.md; every other value says it is an assumption.
extends: stretch
rates:
  lidar_hz: 40.0            # UST-10LX: 25 ms per scan (reference/worlds.md); AMCL and the monitor get every scan
  record_hz: 10.0           # rows at the dataset's 10 Hz, so a window of 60 samples stays 6 s
lidar:
  sensor:
    beams: 1081             # 270 deg in 0.25 deg steps, both ends included (reference/worlds.md)
    fov: 4.71238898038469   # rad: 270 deg (reference/worlds.md)
    center: 3.141592653589793  # rad in the laser frame: the robot's front (Stretch's laser frame is yawed 180 deg); assumption: mounted facing forward, its blind sector behind, as 270 deg scanners are
  range_min: 0.06           # m; reference/worlds.md
  range_max: 10.0           # m; reference/worlds.md (its guaranteed range on white)
  noise_std: 0.02           # m; reference/worlds.md's +-40 mm read as a 2-sigma bound (assumption)
  noise_per_m: 0.0          # time of flight: one accuracy figure at every range (assumption: no growth with range)
  bias_std: 0.01            # m per run; assumption: half the +-40 mm accuracy as a unit's offset
  quantum: 0.001            # m; assumption: Hokuyo's SCIP protocol reports whole millimetres
  azimuth_std: 0.0          # rad; assumption: a fixed encoder grid, no per-point angles as the A1M8 has
  returns:
    white_range: 16.7       # m; assumption: the 10 m guaranteed on white at p = 0.994, as stretch puts the A1M8's 12 m at 20 m
