<!-- RLSF one-legged hopper (Gymnasium Hopper numbers, our own model in local coordinates).
     qpos = (root x, root z [absolute height, 1.25 standing], root pitch, thigh, leg, foot). -->
<mujoco model="rlsf_hopper">
  <compiler angle="radian" inertiafromgeom="true"/>
  <!-- MuJoCo 2.2's default sizes (njmax 500, nconmax 100, a stack of about 10 MB) make mjData
       about 12 MB, which mj_resetData clears at every reset: short episodes then spend their time
       in memset. Under random actions this model used at most 50 constraint rows, 8 contacts and
       800 stack values (d->maxuse_efc, maxuse_con, maxuse_stack), so these leave a wide margin. -->
  <size njmax="300" nconmax="100" nstack="50000"/>
  <option timestep="0.002" integrator="RK4"/>
  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom type="capsule" contype="1" conaffinity="1" condim="1" margin="0.001" solimp="0.8 0.8 0.01"
          solref="0.02 1" friction="0.9 0.005 0.0001"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="200"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="20 20 0.125" condim="3" friction="1 0.005 0.0001"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" axis="1 0 0" limited="false" armature="0" damping="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" ref="1.25" limited="false" armature="0" damping="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false" armature="0" damping="0"/>
      <geom name="torso" fromto="0 0 0.2 0 0 -0.2" size="0.05"/>
      <body name="thigh" pos="0 0 -0.2">
        <joint name="thigh" type="hinge" axis="0 -1 0" range="-2.61799 0"/>
        <geom name="thigh" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="leg" pos="0 0 -0.45">
          <joint name="leg" type="hinge" axis="0 -1 0" range="-2.61799 0"/>
          <geom name="leg" fromto="0 0 0 0 0 -0.5" size="0.04"/>
          <body name="foot" pos="0 0 -0.5">
            <joint name="foot" type="hinge" axis="0 -1 0" range="-0.785398 0.785398"/>
            <geom name="foot" fromto="-0.13 0 0 0.26 0 0" size="0.06" friction="2 0.005 0.0001"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="thigh" joint="thigh"/>
    <motor name="leg" joint="leg"/>
    <motor name="foot" joint="foot"/>
  </actuator>
</mujoco>
