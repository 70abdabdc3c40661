<!-- The Panda arm on the floor, gravity -z. -->
<mujoco model="panda7dof scene">
  <include file="panda7dof.xml"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="1.5 1.5 0.05" rgba="0.9 0.9 0.9 1" contype="0"
      conaffinity="0"/>
  </worldbody>
</mujoco>
