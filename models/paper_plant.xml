<!--
  The paper's plant x'' = f(x, x') + u (Hart, Patil, Bell, Dixon, Sec. VI), robot only.

  Two decoupled hinge joints, each the only joint of its own body, whose inertia about the
  hinge axis is exactly 1 kg m^2 (CoM on the axis), so the generalized mass matrix is the
  identity. No gravity (see <option>), no damping, stiffness, armature or friction loss: the
  only forces are the motors (u, gear 1) and the unknown drift f, which lbcl-mj writes into
  qfrc_applied at every physics step. Units: rad, s, N m; f and u in N m = rad/s^2 here.
  See models/README.md.
-->
<mujoco model="paper_plant">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 0" integrator="Euler"/>

  <default>
    <default class="paper_plant">
      <joint type="hinge" axis="0 0 1" damping="0" stiffness="0" armature="0" frictionloss="0"/>
      <geom type="capsule" size="0.02" fromto="0 0 0 0.3 0 0" contype="0" conaffinity="0"
        rgba="0.3 0.5 0.8 1"/>
      <motor gear="1" ctrlrange="-1000 1000"/>
    </default>
  </default>

  <worldbody>
    <body name="link1" pos="0 0 0" childclass="paper_plant">
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>  <!-- kg, kg m^2 -->
      <joint name="joint1"/>
      <geom name="link1"/>
    </body>
    <body name="link2" pos="0 0.5 0" childclass="paper_plant">
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>  <!-- kg, kg m^2 -->
      <joint name="joint2"/>
      <geom name="link2"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="motor1" joint="joint1" class="paper_plant"/>  <!-- N m, |u| <= 1000 -->
    <motor name="motor2" joint="joint2" class="paper_plant"/>
  </actuator>

  <keyframe>
    <!-- the paper's x(0) = [1.0472, -0.5236] rad, x'(0) = 0 -->
    <key name="home" qpos="1.0472 -0.5236" qvel="0 0"/>
  </keyframe>
</mujoco>
