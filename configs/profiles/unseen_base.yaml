# A base no diagnoser trains on (issue 29, "worlds never trained on"): the stretch profile on a
# loaded Stretch whose dynamics the randomised profile never draws: a payload in the chassis,
# lower wheel speed and acceleration limits, and tyres whose effective radius is not the one
# the drive and odometry assume. Every value is an assumption; what it is meant to be says why.
extends: stretch
robot:
  max_wheel_speed: 0.2      # m/s; assumption: a loaded base limited below stretch_body's 0.3
  max_wheel_accel: 0.15     # m/s^2; assumption: half stretch_body's 0.3, for the load
  payload:
    mass: 10.0              # kg; assumption: a 10 kg load, about half the base's 22 kg (the MJCF's geoms)
    pos: [-0.2, 0.0, 0.09]  # m, base_link; assumption: over the caster, moving the centre of mass back
  wheel_radius_ratio: 0.985 # assumption: tyres compressed 1.5 % under the load; odometry reads long
