<!-- RLSF three-link swimmer in a viscous fluid (Gymnasium Swimmer numbers, our own model). The
     root frame sits 0.5 behind the first link (Gymnasium's layout, whose documentation calls
     qpos[0] the x of the "front tip"); qpos = (x, y, heading, joint 1, joint 2). No contacts. -->
<mujoco model="rlsf_swimmer">
  <compiler angle="radian" inertiafromgeom="true"/>
  <!-- MuJoCo 2.2's default sizes (njmax 500, nconmax 100, a stack of about 10 MB) make mjData
       about 12 MB, which mj_resetData clears at every reset: short episodes then spend their time
       in memset. Under random actions this model used at most 2 constraint rows, 8 contacts and
       800 stack values (d->maxuse_efc, maxuse_con, maxuse_stack), so these leave a wide margin. -->
  <size njmax="100" nconmax="20" nstack="50000"/>
  <option timestep="0.01" integrator="RK4" density="4000" viscosity="0.1"/>
  <default>
    <geom type="capsule" size="0.1" density="1000" contype="0" conaffinity="0" condim="1"/>
    <joint armature="0.1"/>
  </default>
  <worldbody>
    <body name="head">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 1 0"/>
      <joint name="heading" type="hinge" axis="0 0 1"/>
      <geom name="head" fromto="1.5 0 0 0.5 0 0"/>
      <body name="middle" pos="0.5 0 0">
        <joint name="joint1" type="hinge" axis="0 0 1" limited="true" range="-1.74533 1.74533"/>
        <geom name="middle" fromto="0 0 0 -1 0 0"/>
        <body name="tail" pos="-1 0 0">
          <joint name="joint2" type="hinge" axis="0 0 1" limited="true" range="-1.74533 1.74533"/>
          <geom name="tail" fromto="0 0 0 -1 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="joint1" joint="joint1" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="joint2" joint="joint2" gear="150" ctrllimited="true" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
