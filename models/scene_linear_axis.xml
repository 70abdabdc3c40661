<!-- The linear axis standing upright: gravity -z along the slide. -->
<mujoco model="linear_axis scene">
  <include file="linear_axis.xml"/>
  <option timestep="0.001" integrator="Euler" gravity="0 0 -9.81"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="rail" type="box" pos="0 -0.06 0.5" size="0.02 0.01 0.3" rgba="0.3 0.3 0.35 1"
      contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
