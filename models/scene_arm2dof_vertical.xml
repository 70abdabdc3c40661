<!-- The harder case: the same arm with gravity along -y, in the plane of motion. -->
<mujoco model="arm2dof vertical scene">
  <include file="arm2dof.xml"/>
  <option timestep="0.001" integrator="Euler" gravity="0 -9.81 0"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="wall" type="plane" size="1 1 0.05" pos="0 0 -0.05" rgba="0.9 0.9 0.9 1"
      contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
