<!-- RLSF planar biped (Gymnasium Walker2d numbers, our own model in local coordinates).
     qpos = (root x, root z [absolute height, 1.25 standing], root pitch, right thigh, leg, foot,
     left thigh, leg, foot). -->
<mujoco model="rlsf_walker2d">
  <compiler angle="radian" inertiafromgeom="true"/>
  <!-- MuJoCo 2.2's default sizes (njmax 500, nconmax 100, a stack of about 10 MB) make mjData
       about 12 MB, which mj_resetData clears at every reset: short episodes then spend their time
       in memset. Under random actions this model used at most 50 constraint rows, 8 contacts and
       800 stack values (d->maxuse_efc, maxuse_con, maxuse_stack), so these leave a wide margin. -->
  <size njmax="300" nconmax="100" nstack="50000"/>
  <option timestep="0.002" integrator="RK4"/>
  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <geom type="capsule" contype="1" conaffinity="0" condim="3" density="1000" friction="0.9 0.1 0.1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="100"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="40 40 40" conaffinity="1" friction="0.7 0.1 0.1"/>
    <body name="torso" pos="0 0 1.25">
      <joint name="rootx" type="slide" axis="1 0 0" limited="false" armature="0" damping="0"/>
      <joint name="rootz" type="slide" axis="0 0 1" ref="1.25" limited="false" armature="0" damping="0"/>
      <joint name="rooty" type="hinge" axis="0 1 0" limited="false" armature="0" damping="0"/>
      <geom name="torso" fromto="0 0 0.2 0 0 -0.2" size="0.05"/>
      <body name="right_thigh" pos="0 0 -0.2">
        <joint name="right_thigh" type="hinge" axis="0 -1 0" range="-2.61799 0"/>
        <geom name="right_thigh" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="right_leg" pos="0 0 -0.45">
          <joint name="right_leg" type="hinge" axis="0 -1 0" range="-2.61799 0"/>
          <geom name="right_leg" fromto="0 0 0 0 0 -0.5" size="0.04"/>
          <body name="right_foot" pos="0 0 -0.5">
            <joint name="right_foot" type="hinge" axis="0 -1 0" range="-0.785398 0.785398"/>
            <geom name="right_foot" fromto="0 0 0 0.2 0 0" size="0.06"/>
          </body>
        </body>
      </body>
      <body name="left_thigh" pos="0 0 -0.2">
        <joint name="left_thigh" type="hinge" axis="0 -1 0" range="-2.61799 0"/>
        <geom name="left_thigh" fromto="0 0 0 0 0 -0.45" size="0.05"/>
        <body name="left_leg" pos="0 0 -0.45">
          <joint name="left_leg" type="hinge" axis="0 -1 0" range="-2.61799 0"/>
          <geom name="left_leg" fromto="0 0 0 0 0 -0.5" size="0.04"/>
          <body name="left_foot" pos="0 0 -0.5">
            <joint name="left_foot" type="hinge" axis="0 -1 0" range="-0.785398 0.785398"/>
            <geom name="left_foot" fromto="0 0 0 0.2 0 0" size="0.06" friction="1.9 0.1 0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="right_thigh" joint="right_thigh"/>
    <motor name="right_leg" joint="right_leg"/>
    <motor name="right_foot" joint="right_foot"/>
    <motor name="left_thigh" joint="left_thigh"/>
    <motor name="left_leg" joint="left_leg"/>
    <motor name="left_foot" joint="left_foot"/>
  </actuator>
</mujoco>
