<mujoco model="gripper_arm">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002"/>
  <worldbody>
    <body name="base">
      <inertial pos="0 0 0.05" mass="2" diaginertia="0.01 0.01 0.01"/>
      <joint name="shoulder" axis="0 0 1" range="-3 3" damping="0.2" armature="0.1"/>
      <geom type="cylinder" size="0.05 0.05"/>
      <body name="upper" pos="0 0 0.1">
        <inertial pos="0.15 0 0" mass="1.2" diaginertia="0.002 0.01 0.01"/>
        <joint name="elbow" axis="0 1 0" range="-2 2" damping="0.2" armature="0.1"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
        <body name="hand" pos="0.3 0 0">
          <inertial pos="0.03 0 0" mass="0.4" diaginertia="0.0005 0.0005 0.0005"/>
          <joint name="wrist" axis="1 0 0" range="-2 2" damping="0.05" armature="0.05"/>
          <geom type="box" size="0.03 0.03 0.03"/>
          <body name="left_finger" pos="0.05 0.02 0">
            <inertial pos="0.02 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
            <joint name="finger_l" type="slide" axis="0 1 0" range="0 0.04"/>
            <geom type="box" size="0.02 0.005 0.01"/>
          </body>
          <body name="right_finger" pos="0.05 -0.02 0">
            <inertial pos="0.02 0 0" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>
            <joint name="finger_r" type="slide" axis="0 -1 0" range="0 0.04"/>
            <geom type="box" size="0.02 0.005 0.01"/>
          </body>
        </body>
      </body>
    </body>
    <body name="cube" pos="0.5 0 0.05"><freejoint/><geom type="box" size="0.02 0.02 0.02" mass="0.1"/></body>
  </worldbody>
  <tendon><fixed name="split"><joint joint="finger_l" coef="0.5"/><joint joint="finger_r" coef="0.5"/></fixed></tendon>
  <equality><joint joint1="finger_l" joint2="finger_r"/></equality>
  <actuator>
    <motor name="m_shoulder" joint="shoulder" ctrlrange="-30 30"/>
    <position name="p_elbow" joint="elbow" kp="200" forcerange="-25 25"/>
    <motor name="m_wrist" joint="wrist" ctrlrange="-5 5"/>
    <position name="grip" tendon="split" kp="50" ctrlrange="0 0.04"/>
  </actuator>
</mujoco>
