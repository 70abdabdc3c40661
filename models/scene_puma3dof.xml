<!-- The PUMA 3-DOF arm on its pedestal, gravity -z (the shoulder and elbow carry the arm). -->
<mujoco model="puma3dof scene">
  <include file="puma3dof.xml"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="1.5 1.5 0.05" rgba="0.9 0.9 0.9 1" contype="0"
      conaffinity="0"/>
    <geom name="pedestal" type="cylinder" fromto="0 0 0 0 0 0.46" size="0.1" rgba="0.3 0.3 0.35 1"
      contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
