<!-- RLSF cart-pole (Gymnasium InvertedPendulum numbers, our own model): a cart on a rail of
     half-length 1 and a hinged pole of length 0.6; nothing collides. qpos = (cart x, pole angle). -->
<mujoco model="rlsf_inverted_pendulum">
  <compiler angle="radian" inertiafromgeom="true"/>
  <!-- MuJoCo 2.2's default sizes (njmax 500, nconmax 100, a stack of about 10 MB) make mjData
       about 12 MB, which mj_resetData clears at every reset: short episodes then spend their time
       in memset. Under random actions this model used at most 2 constraint rows, 8 contacts and
       800 stack values (d->maxuse_efc, maxuse_con, maxuse_stack), so these leave a wide margin. -->
  <size njmax="100" nconmax="20" nstack="50000"/>
  <option timestep="0.02" integrator="RK4" gravity="0 0 -9.81"/>
  <default>
    <joint limited="true" damping="1" armature="0"/>
    <geom contype="0" conaffinity="0" friction="1 0.1 0.1"/>
  </default>
  <worldbody>
    <geom name="rail" type="capsule" fromto="-1 0 0 1 0 0" size="0.02"/>
    <body name="cart">
      <joint name="slider" type="slide" axis="1 0 0" range="-1 1"/>
      <geom name="cart" type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.1"/>
      <body name="pole">
        <joint name="hinge" type="hinge" axis="0 1 0" range="-1.5708 1.5708"/>
        <geom name="pole" type="capsule" fromto="0 0 0 0.001 0 0.6" size="0.049"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slider" gear="100" ctrllimited="true" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
