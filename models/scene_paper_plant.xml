<!-- Scene for the paper plant: the robot file plus light and floor (for viewing only). -->
<mujoco model="paper_plant scene">
  <include file="paper_plant.xml"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="1 1 0.05" pos="0 0 -0.1" rgba="0.9 0.9 0.9 1"
      contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
