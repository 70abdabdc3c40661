<!--
  A two-link planar arm (robot only): shoulder and elbow hinges about z, links along x.

  Realistic small-arm scale (see models/README.md for every value and why): aluminium-like
  links of 0.30 m and 0.25 m, 1.2 kg and 0.8 kg, rotor armature, viscous damping, and smooth
  Coulomb friction tau_c = F_c tanh(qdot / v_s). MuJoCo applies the damping itself; the smooth
  Coulomb term is not a MuJoCo feature (frictionloss is a constraint whose force depends on the
  applied torque), so its parameters live here as <custom> numerics and lbcl-mj applies it as a
  generalized force at every physics step. The same file feeds MuJoCo and Pinocchio.
  Units: m, kg, kg m^2, s, rad, N m.
-->
<mujoco model="arm2dof">
  <compiler angle="radian" autolimits="true"/>

  <custom>
    <numeric name="coulomb_friction" data="0.03 0.02"/>  <!-- F_c per joint [N m] -->
    <numeric name="coulomb_velocity" data="0.05"/>       <!-- v_s, tanh width [rad/s] -->
  </custom>

  <default>
    <default class="arm2dof">
      <joint type="hinge" axis="0 0 1" armature="0.02" damping="0.02" frictionloss="0"/>
      <geom type="capsule" contype="0" conaffinity="0" density="0"/>
      <default class="link">
        <geom rgba="0.75 0.75 0.8 1"/>
      </default>
      <default class="joint_housing">
        <geom type="cylinder" size="0.04 0.03" rgba="0.2 0.2 0.25 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="upper_arm" childclass="arm2dof">
      <!-- rod of 0.30 m, 1.2 kg: I = m l^2 / 12 about the CoM -->
      <inertial pos="0.15 0 0" mass="1.2" diaginertia="0.00054 0.009 0.009"/>
      <joint name="shoulder" damping="0.02"/>
      <geom name="shoulder_housing" class="joint_housing"/>
      <geom name="upper_arm" class="link" size="0.03" fromto="0 0 0 0.30 0 0"/>
      <body name="forearm" pos="0.30 0 0">
        <!-- rod of 0.25 m, 0.8 kg -->
        <inertial pos="0.125 0 0" mass="0.8" diaginertia="0.00025 0.00417 0.00417"/>
        <joint name="elbow" damping="0.015"/>
        <geom name="elbow_housing" class="joint_housing" size="0.032 0.025"/>
        <geom name="forearm" class="link" size="0.025" fromto="0 0 0 0.25 0 0"/>
        <site name="tool" pos="0.25 0 0" size="0.01"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder" joint="shoulder" gear="1" ctrlrange="-25 25"/>  <!-- N m -->
    <motor name="elbow" joint="elbow" gear="1" ctrlrange="-12 12"/>        <!-- N m -->
  </actuator>

  <keyframe>
    <key name="home" qpos="0.7 0"/>  <!-- the circular reference's start [rad] -->
  </keyframe>
</mujoco>
