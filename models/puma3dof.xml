<!--
  The first three joints of a Unimation PUMA 560 (waist, shoulder, elbow), robot only.

  Kinematics, link masses, centres of mass, inertias, motor inertias Jm and gear ratios G are
  the published values of Armstrong, Khatib and Burdick (1986), "The explicit dynamic model and
  inertial parameters of the PUMA 560 arm", in their modified Denavit-Hartenberg frames: each
  body frame is link frame i, its joint turns about the body's z axis. The wrist (links 4-6,
  0.82 + 0.34 + 0.09 kg) is lumped at the wrist centre. Motor-referenced viscous (B) and Coulomb
  (Tc) friction are the consensus values of Corke and Armstrong-Helouvry (1994), referred to the
  joints: armature = Jm G^2, damping = B G^2, Coulomb level = Tc |G| (smooth, tanh with v_s).
  The motors drive the joints through their gears (negative for the waist and the elbow), so
  ctrl is motor torque [N m] and the joint torque is G * ctrl. See models/README.md.
  Units: m, kg, kg m^2, s, rad, N m.
-->
<mujoco model="puma3dof">
  <compiler angle="radian" autolimits="true"/>

  <custom>
    <numeric name="coulomb_friction" data="24.7314 13.5847 7.0892"/>  <!-- Tc |G| [N m] -->
    <numeric name="coulomb_velocity" data="0.05"/>                    <!-- v_s [rad/s] -->
  </custom>

  <default>
    <default class="puma">
      <joint type="hinge" axis="0 0 1" frictionloss="0"/>
      <geom type="capsule" contype="0" conaffinity="0" density="0" rgba="0.8 0.8 0.78 1"/>
      <motor ctrlrange="-1 1"/>  <!-- motor torque [N m] (assumed peak; see README) -->
    </default>
  </default>

  <worldbody>
    <body name="waist" pos="0 0 0.6604" childclass="puma">
      <!-- AKB give I_zz = 0.35 kg m^2 and no mass: the CoM is on the waist axis, so the
           mass does not enter the dynamics; 1 kg there satisfies MuJoCo. I_xx, I_yy never
           enter either (the link turns about z only); 0.18 keeps the tensor physical. -->
      <inertial pos="0 0 0" mass="1" diaginertia="0.18 0.18 0.35"/>
      <joint name="waist" range="-2.8 2.8" armature="1.1408" damping="5.8018"/>
      <geom name="waist" fromto="0 0 -0.2 0 0 0" size="0.09"/>
      <!-- link frame 2: alpha_1 = -pi/2, d_2 = 0.2435 m -->
      <body name="upper_arm" pos="0 0.2435 0" euler="-1.5707963267948966 0 0">
        <inertial pos="0.068 0.006 -0.016" mass="17.4" diaginertia="0.13 0.524 0.539"/>
        <joint name="shoulder" range="-2.2 2.2" armature="4.7542" damping="9.4969"/>
        <geom name="upper_arm" fromto="0 0 0 0.4318 0 0" size="0.07"/>
        <!-- link frame 3: a_2 = 0.4318 m, d_3 = -0.0934 m -->
        <body name="forearm" pos="0.4318 0 -0.0934">
          <inertial pos="0 -0.070 0.014" mass="4.8" diaginertia="0.066 0.0125 0.066"/>
          <joint name="elbow" range="-2.5 2.5" armature="0.8624" damping="3.9804"/>
          <geom name="forearm" fromto="0 0 0 -0.0203 -0.4331 0" size="0.045"/>
          <!-- wrist centre, link frame 4: alpha_3 = pi/2, a_3 = -0.0203 m, d_4 = 0.4331 m -->
          <body name="wrist" pos="-0.0203 -0.4331 0">
            <inertial pos="0 0 0" mass="1.25" diaginertia="0.00225 0.00225 0.00174"/>
            <geom name="wrist" type="sphere" size="0.05"/>
            <site name="tool" pos="0 0 0" size="0.01"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="waist" joint="waist" gear="-62.6111" class="puma"/>
    <motor name="shoulder" joint="shoulder" gear="107.815" class="puma"/>
    <motor name="elbow" joint="elbow" gear="-53.7063" class="puma"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 -0.5 0.8"/>
  </keyframe>
</mujoco>
