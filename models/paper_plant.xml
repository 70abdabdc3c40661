<!--
  The paper's plant x'' = f(x, x') + u (Hart, Patil, Bell, Dixon, Sec. VI), robot only.

  Two hinge joints with perpendicular axes (z, then x) meeting at one point, in one kinematic
  chain (so that Pinocchio's MJCF parser, which reads a single body tree, sees both joints).
  Both links have their CoM at that point and link2's inertia is spherical, so its inertia about
  z does not change as joint2 turns: the generalized mass matrix is the identity at every q
  (inertia + armature = 1 kg m^2 on each joint; to round-off, see tests/test_models.py), and
  there are no Coriolis, centripetal or gravity terms. No damping, stiffness or friction loss:
  the only forces are the motors (u, gear 1) and the unknown drift f, which lbcl-mj writes into
  qfrc_applied at every physics step. Units: rad, s, N m; f and u in N m = rad/s^2 here.
  See models/README.md.
-->
<mujoco model="paper_plant">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 0" integrator="Euler"/>

  <default>
    <default class="paper_plant">
      <joint type="hinge" damping="0" stiffness="0" frictionloss="0"/>
      <geom type="capsule" size="0.02" contype="0" conaffinity="0" rgba="0.3 0.5 0.8 1"/>
      <motor gear="1" ctrlrange="-1000 1000"/>
    </default>
  </default>

  <worldbody>
    <body name="link1" childclass="paper_plant">
      <inertial pos="0 0 0" mass="1" diaginertia="0.25 0.25 0.25"/>  <!-- kg, kg m^2 -->
      <joint name="joint1" axis="0 0 1" armature="0.25"/>  <!-- 0.25 + 0.25 + 0.5 = 1 kg m^2 -->
      <geom name="link1" fromto="0 0 0 0.3 0 0"/>
      <body name="link2">
        <inertial pos="0 0 0" mass="1" diaginertia="0.5 0.5 0.5"/>  <!-- spherical [kg m^2] -->
        <joint name="joint2" axis="1 0 0" armature="0.5"/>  <!-- 0.5 + 0.5 = 1 kg m^2 -->
        <geom name="link2" fromto="0 0 0 0 0.3 0" rgba="0.8 0.5 0.3 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="motor1" joint="joint1" class="paper_plant"/>  <!-- N m, |u| <= 1000 -->
    <motor name="motor2" joint="joint2" class="paper_plant"/>
  </actuator>

  <keyframe>
    <!-- the paper's x(0) = [1.0472, -0.5236] rad, x'(0) = 0 -->
    <key name="home" qpos="1.0472 -0.5236"/>
  </keyframe>
</mujoco>
