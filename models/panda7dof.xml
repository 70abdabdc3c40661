<!--
  A 7-DOF Franka Emika Panda arm (without hand), robot only.

  Link masses, centres of mass and inertia tensors (about the centre of mass, in the link
  frames) are the identified, physically feasible values of Gaz, Cognetti, Oliva, Robuffo
  Giordano and De Luca (2019), "Dynamic identification of the Franka Emika Panda robot with
  retrieval of feasible parameters using penalty-based optimization", IEEE RA-L 4(4), Tables
  VIII-IX of the supplementary material. Kinematics (Craig's modified Denavit-Hartenberg
  parameters), joint ranges and joint-torque limits are Franka's published specifications:
  each body frame is link frame i, its joint turns about the body's z axis. Gaz et al.
  identify the links, not the drives: the rotor inertia (armature), viscous damping and smooth
  Coulomb levels here are assumed values of the right order (models/README.md). Geoms are
  visual only (no contacts). Units: m, kg, kg m^2, s, rad, N m.
-->
<mujoco model="panda7dof">
  <compiler angle="radian" autolimits="true"/>

  <custom>
    <numeric name="coulomb_friction" data="0.5 0.5 0.5 0.5 0.2 0.2 0.2"/>  <!-- assumed [N m] -->
    <numeric name="coulomb_velocity" data="0.05"/>                         <!-- v_s [rad/s] -->
  </custom>

  <default>
    <default class="panda">
      <joint type="hinge" axis="0 0 1" frictionloss="0"/>
      <geom contype="0" conaffinity="0" density="0" rgba="0.95 0.95 0.95 1"/>
      <default class="big">  <!-- joints 1-4 -->
        <joint armature="0.1" damping="0.5"/>   <!-- assumed [kg m^2], [N m s/rad] -->
        <motor ctrlrange="-87 87"/>             <!-- joint-torque limit [N m] -->
      </default>
      <default class="small">  <!-- joints 5-7 -->
        <joint armature="0.05" damping="0.2"/>
        <motor ctrlrange="-12 12"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="link0" childclass="panda">
      <geom name="link0" type="cylinder" fromto="0 0 0 0 0 0.14" size="0.07"/>
        <body name="link1" pos="0 0 0.333">
          <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.70337 -0.000139 0.006772 0.70661 0.019169 0.009117, in principal form -->
          <inertial pos="0.003875 0.002081 0" mass="4.970684"
            diaginertia="0.00852455627754 0.703435429234 0.707137014489" quat="0.501217692342 -0.493869538433 -0.492246574633 -0.512412932753"/>
          <joint name="joint1" class="big" range="-2.8973 2.8973"/>
          <geom name="link1" type="sphere" size="0.06"/>
          <body name="link2" pos="0 0 0" euler="-1.5707963267948966 0 0">
            <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.007962 -0.003925 0.010254 0.02811 0.000704 0.025995, in principal form -->
            <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926"
              diaginertia="0.00273425049799 0.0283001069368 0.0310326425652" quat="-0.205805094255 0.953457904721 0.0320299927748 -0.218028362068"/>
            <joint name="joint2" class="big" range="-1.7628 1.7628"/>
            <geom name="link2" type="sphere" size="0.06"/>
            <body name="link3" pos="0 -0.316 0" euler="1.5707963267948966 0 0">
              <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.037242 -0.004761 -0.011396 0.036155 -0.012805 0.01083, in principal form -->
              <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604"
                diaginertia="0.00124635444072 0.0414792572707 0.0415013882886" quat="0.503374860445 0.290419818899 0.493781780997 -0.64687682863"/>
              <joint name="joint3" class="big" range="-2.8973 2.8973"/>
              <geom name="link3" type="sphere" size="0.06"/>
              <body name="link4" pos="0.0825 0 0" euler="1.5707963267948966 0 0">
                <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.025853 0.007796 -0.001332 0.019552 0.008641 0.028323, in principal form -->
                <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895"
                  diaginertia="0.0106200833338 0.028148276242 0.0349596404241" quat="0.00402758100748 0.528055825166 0.753308644323 -0.392003712338"/>
                <joint name="joint4" class="big" range="-3.0718 -0.0698"/>
                <geom name="link4" type="sphere" size="0.06"/>
                <body name="link5" pos="-0.0825 0.384 0" euler="-1.5707963267948966 0 0">
                  <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.035549 -0.002117 -0.004037 0.029474 0.000229 0.008627, in principal form -->
                  <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946"
                    diaginertia="0.00803437047261 0.0288530912607 0.0367625382667" quat="0.108351802388 0.748990079214 -0.0911049734244 0.647281725352"/>
                  <joint name="joint5" class="small" range="-2.8973 2.8973"/>
                  <geom name="link5" type="sphere" size="0.045"/>
                  <body name="link6" pos="0 0 0" euler="1.5707963267948966 0 0">
                    <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.001964 0.000109 -0.001158 0.004354 0.000341 0.005433, in principal form -->
                    <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555"
                      diaginertia="0.00159786506923 0.0043103737042 0.00584276122657" quat="0.98386767765 -0.0917811017469 -0.14478662524 -0.0511610729826"/>
                    <joint name="joint6" class="small" range="-0.0175 3.7525"/>
                    <geom name="link6" type="sphere" size="0.045"/>
                    <body name="link7" pos="0.088 0 0" euler="1.5707963267948966 0 0">
                      <!-- Gaz et al. I (Ixx Ixy Ixz Iyy Iyz Izz) = 0.012516 -0.000428 -0.001196 0.010027 -0.000741 0.004815, in principal form -->
                      <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522"
                        diaginertia="0.00451802998092 0.0101054771444 0.0127344928747" quat="0.091860790198 0.753986575084 0.0159081106507 0.650240549207"/>
                      <joint name="joint7" class="small" range="-2.8973 2.8973"/>
                      <geom name="link7" type="sphere" size="0.045"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="joint1" joint="joint1" class="big"/>
    <motor name="joint2" joint="joint2" class="big"/>
    <motor name="joint3" joint="joint3" class="big"/>
    <motor name="joint4" joint="joint4" class="big"/>
    <motor name="joint5" joint="joint5" class="small"/>
    <motor name="joint6" joint="joint6" class="small"/>
    <motor name="joint7" joint="joint7" class="small"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 -0.785398 0 -2.356194 0 1.570796 0.785398"/>  <!-- Franka "ready" -->
  </keyframe>
</mujoco>
