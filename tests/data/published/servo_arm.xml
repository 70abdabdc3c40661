<mujoco model="servo_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002"/>
  <default>
    <default class="arm">
      <joint axis="0 0 1" armature="0.05" damping="0.1" frictionloss="0.2" actuatorfrcrange="-20 20"/>
      <general gaintype="fixed" biastype="affine" gainprm="500" biasprm="0 -500 -50"/>
      <geom type="capsule" size="0.03"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="link1" childclass="arm">
      <inertial pos="0.15 0 0" mass="1.5" diaginertia="0.002 0.012 0.012"/>
      <joint name="j1" range="-2.9 2.9"/>
      <geom fromto="0 0 0 0.3 0 0"/>
      <body name="link2" pos="0.3 0 0">
        <inertial pos="0.12 0 0" mass="1.0" diaginertia="0.001 0.005 0.005"/>
        <joint name="j2" range="-2.5 2.5"/>
        <geom fromto="0 0 0 0.25 0 0"/>
      </body>
    </body>
    <body name="target" pos="0.4 0.4 0.1" mocap="true"><geom type="sphere" size="0.02" contype="0" conaffinity="0"/></body>
  </worldbody>
  <actuator>
    <general class="arm" name="a1" joint="j1" ctrlrange="-2.9 2.9"/>
    <general class="arm" name="a2" joint="j2" ctrlrange="-2.5 2.5"/>
  </actuator>
  <sensor><jointpos joint="j1"/></sensor>
  <keyframe><key name="home" qpos="0.5 0.2" ctrl="0.5 0.2"/></keyframe>
</mujoco>
