<!--
  Hello Robot Stretch 2 mobile base built from primitives, for fast 2D LiDAR ray casting.
  base_link sits on the floor under the midpoint of the wheel axle, x forward, z up (ROS REP 103).
  Every number and its public source is listed in README.md beside this file.
  Robot geoms are in group 1 so that the LiDAR, which casts against group 0 only, never sees them.
-->
<mujoco model="stretch_base">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="stretch">
      <geom group="1" rgba="0.15 0.15 0.17 1"/>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="stretch">
      <freejoint name="base_free"/>
      <geom name="chassis" type="box" pos="-0.11 0 0.09" size="0.16 0.17 0.06" mass="18.16"/>
      <geom name="mast" type="box" pos="-0.07 0.11 0.76" size="0.05 0.035 0.61" mass="3.5"
            rgba="0.75 0.75 0.78 1"/>
      <geom name="laser_puck" type="cylinder" pos="0.004 0 0.1664" size="0.035 0.02" mass="0.24"
            rgba="0.05 0.05 0.05 1"/>
      <geom name="caster" type="sphere" pos="-0.24 0 0.02" size="0.02" mass="0.1"
            condim="1" priority="1" friction="0 0 0"/>
      <site name="imu" pos="0 0 0.09" size="0.01"/>
      <site name="laser" pos="0.004 0 0.1664" quat="0 0 0 1" size="0.01"/>

      <body name="left_wheel" pos="0 0.15765 0.0508">
        <joint name="left_wheel" type="hinge" axis="0 1 0" armature="0.05" damping="0.01"/>
        <geom name="left_wheel" type="cylinder" size="0.0508 0.0125" quat="0.70710678 -0.70710678 0 0"
              mass="0.5" rgba="0.3 0.3 0.3 1"/>
      </body>
      <body name="right_wheel" pos="0 -0.15765 0.0508">
        <joint name="right_wheel" type="hinge" axis="0 1 0" armature="0.05" damping="0.01"/>
        <geom name="right_wheel" type="cylinder" size="0.0508 0.0125" quat="0.70710678 -0.70710678 0 0"
              mass="0.5" rgba="0.3 0.3 0.3 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="left_wheel" joint="left_wheel" kv="100" ctrlrange="-10 10" forcerange="-20 20"/>
    <velocity name="right_wheel" joint="right_wheel" kv="100" ctrlrange="-10 10" forcerange="-20 20"/>
  </actuator>

  <sensor>
    <accelerometer name="imu_acc" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
  </sensor>
</mujoco>
