<!--
  maapf differential-drive robot: a round base (radius 0.22 m) on two driven wheels and a
  passive rear caster, with an IMU. Menagerie conventions: default classes for visual
  (group 2) and collision (group 3) geoms, velocity actuators with ctrlrange, a `home` key.
  The base frame sits on the wheel axle, midway between the wheels; x forward, z up.
  Dimensions and limits: assets/README.md.
-->
<mujoco model="maapf_diffdrive">
  <compiler angle="radian" autolimits="true"/>

  <option integrator="implicitfast" cone="elliptic"/>

  <default>
    <default class="diffdrive">
      <geom solref="0.01 1" solimp="0.95 0.99 0.001"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <!-- Robot geoms collide with the world (contype 2 there) but not with each other. -->
      <default class="collision">
        <geom group="3" contype="1" conaffinity="2" density="0"/>
        <!-- A sphere touches the ground right under the axle (a cylinder's contact slides to its
             rim and widens the effective track). -->
        <default class="wheel_collision">
          <geom type="sphere" size="0.07" friction="1.0 0.01 0.001" condim="3"/>
        </default>
        <!-- Frictionless sphere: the caster slides, it never drags (priority beats the terrain). -->
        <default class="caster_collision">
          <geom type="sphere" size="0.03" priority="1" condim="1"/>
        </default>
      </default>
      <default class="wheel">
        <joint type="hinge" axis="0 1 0" armature="0.01" damping="0.005" frictionloss="0"/>
      </default>
      <default class="wheel_motor">
        <velocity kv="5.0" ctrlrange="-12 12" forcerange="-4 4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="body" rgba="0.15 0.45 0.85 1"/>
    <material name="trim" rgba="0.9 0.9 0.92 1"/>
    <material name="tyre" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <body name="base" pos="0 0 0.07" childclass="diffdrive">
      <freejoint name="root"/>
      <!-- Centre of mass low (batteries at the bottom) and 2 cm behind the axle: the wheels, not
           the frictionless caster, carry the load when climbing (at 3 cm behind, 5 cm up the
           caster took 46 % of it on a 25° climb and the wheels slipped). -->
      <inertial pos="-0.02 0 0" mass="4.0" diaginertia="0.055 0.055 0.1"/>
      <geom name="chassis" class="collision" type="cylinder" size="0.22 0.05" pos="0 0 0.04"/>
      <geom name="chassis_visual" class="visual" type="cylinder" size="0.22 0.05" pos="0 0 0.04"
            material="body"/>
      <geom name="deck_visual" class="visual" type="cylinder" size="0.2 0.005" pos="0 0 0.095"
            material="trim"/>
      <geom name="mast_visual" class="visual" type="cylinder" size="0.03 0.06" pos="0.06 0 0.15"
            material="trim"/>
      <geom name="heading_visual" class="visual" type="box" size="0.04 0.01 0.006"
            pos="0.16 0 0.1" material="trim"/>
      <site name="imu" pos="0 0 0.05" size="0.01"/>
      <site name="sensor" pos="0.06 0 0.23" size="0.015" rgba="1 0.3 0.1 1"/>
      <camera name="onboard" pos="0.2 0 0.2" xyaxes="0 -1 0 0.3 0 1" fovy="80"/>

      <body name="left_wheel" pos="0 0.15 0">
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.0004 0.00074 0.0004"/>
        <joint name="left_wheel" class="wheel"/>
        <geom name="left_wheel" class="wheel_collision"/>
        <geom class="visual" type="cylinder" size="0.07 0.02" zaxis="0 1 0" material="tyre"/>
      </body>
      <body name="right_wheel" pos="0 -0.15 0">
        <inertial pos="0 0 0" mass="0.3" diaginertia="0.0004 0.00074 0.0004"/>
        <joint name="right_wheel" class="wheel"/>
        <geom name="right_wheel" class="wheel_collision"/>
        <geom class="visual" type="cylinder" size="0.07 0.02" zaxis="0 1 0" material="tyre"/>
      </body>
      <geom name="caster" class="caster_collision" pos="-0.16 0 -0.04"/>
      <geom class="visual" type="sphere" size="0.03" pos="-0.16 0 -0.04" material="trim"/>
    </body>
  </worldbody>

  <actuator>
    <velocity name="left_wheel" class="wheel_motor" joint="left_wheel"/>
    <velocity name="right_wheel" class="wheel_motor" joint="right_wheel"/>
  </actuator>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <framequat name="imu_quat" objtype="site" objname="imu"/>
    <velocimeter name="imu_vel" site="imu"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0 0.07 1 0 0 0 0 0" ctrl="0 0"/>
  </keyframe>
</mujoco>
