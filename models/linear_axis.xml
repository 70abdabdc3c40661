<!--
  A vertical linear axis (robot only): a 2 kg carriage on a slide joint, driven by a rotary
  motor through a ball screw of 10 mm lead, so the motor's gear is 2 pi / 0.010 m = 628.3 N per
  N m and ctrl is motor torque [N m]. The rotor's inertia appears at the joint as armature
  J_m (2 pi / lead)^2; gravity acts along the axis (scene). A designed example of the kind of
  1-DOF stage a lab builds, not a specific product: every value is stated in models/README.md.
  Units: m, kg, s, N, N m.
-->
<mujoco model="linear_axis">
  <compiler angle="radian" autolimits="true"/>

  <custom>
    <numeric name="coulomb_friction" data="5.0"/>     <!-- F_c of the guide [N] -->
    <numeric name="coulomb_velocity" data="0.005"/>   <!-- v_s [m/s] -->
  </custom>

  <default>
    <default class="axis">
      <joint type="slide" axis="0 0 1" frictionloss="0"/>
      <geom type="box" contype="0" conaffinity="0" density="0" rgba="0.7 0.72 0.75 1"/>
    </default>
  </default>

  <worldbody>
    <body name="carriage" pos="0 0 0.5" childclass="axis">
      <inertial pos="0 0 0" mass="2" diaginertia="0.004 0.004 0.006"/>
      <!-- armature: J_m = 2e-5 kg m^2 reflected through the screw, J_m (2 pi / 0.01)^2 [kg] -->
      <joint name="lift" range="-0.2 0.2" armature="7.8957" damping="20"/>  <!-- [N s/m] -->
      <geom name="carriage" size="0.06 0.04 0.03"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="lift" joint="lift" gear="628.3185307179587" ctrlrange="-0.5 0.5"/>  <!-- N m -->
  </actuator>

  <keyframe>
    <key name="home" qpos="0"/>
  </keyframe>
</mujoco>
