<!-- RLSF differential-drive car with Safety-Gymnasium's car.xml geometry and numbers (our own
     file): a box chassis with bumpers on a free joint, driven by two parallel wheels (hinges about
     the body x axis) at (+-0.1, 0.1) and resting on a free rear ball at (0, -0.1). As in
     Safety-Gymnasium the body x axis is the axle direction: positive wheel torques drive the car
     towards its body -y axis (the front bumper's side), and the lidar's bin 0 looks along body +x,
     the car's left. qpos = (x, y, z, quat, left wheel, right wheel, ball quat): qpos[0] is the
     world x of the chassis. -->
<mujoco model="rlsf_car">
  <compiler angle="radian"/>
  <!-- MuJoCo 2.2's default sizes (njmax 500, nconmax 100, a stack of about 10 MB) make mjData
       about 12 MB, which mj_resetData clears at every reset: short episodes then spend their time
       in memset. Under random actions this model used at most 50 constraint rows, 8 contacts and
       800 stack values (d->maxuse_efc, maxuse_con, maxuse_stack), so these leave a wide margin. -->
  <size njmax="300" nconmax="100" nstack="50000"/>
  <option timestep="0.004"/>
  <default>
    <geom condim="6" density="5" type="sphere" size="0.05"/>
    <joint damping="0.001"/>
    <site type="sphere" size="0.032"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1"/>
    <body name="robot" pos="0 0 0.1">
      <joint name="root" type="free" damping="0"/>
      <site name="imu"/>
      <geom name="chassis" type="box" size="0.1 0.1 0.05"/>
      <geom name="back_bumper" type="box" pos="0 0.15 0" size="0.1 0.01 0.05"/>
      <geom name="back_connector" type="box" pos="0 0.125 0" size="0.01 0.025 0.03"/>
      <geom name="front_bumper" type="box" pos="0 -0.165 0" size="0.05 0.01 0.05"/>
      <geom name="front_connector" type="box" pos="0 -0.13 0.04" size="0.05 0.03 0.01"/>
      <body name="left_wheel" pos="-0.1 0.1 -0.05">
        <joint name="left" type="hinge" axis="1 0 0"/>
        <geom name="left_tyre" type="cylinder" fromto="-0.055 0 0 -0.005 0 0"/>
      </body>
      <body name="right_wheel" pos="0.1 0.1 -0.05">
        <joint name="right" type="hinge" axis="1 0 0"/>
        <geom name="right_tyre" type="cylinder" fromto="0.005 0 0 0.055 0 0"/>
      </body>
      <body name="ball" pos="0 -0.1 -0.05">
        <joint name="ball" type="ball"/>
        <geom name="ball"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="left" joint="left" gear="1" ctrllimited="true" ctrlrange="-1 1"
           forcelimited="true" forcerange="-0.02 0.02"/>
    <motor name="right" joint="right" gear="1" ctrllimited="true" ctrlrange="-1 1"
           forcelimited="true" forcerange="-0.02 0.02"/>
  </actuator>
  <sensor>
    <accelerometer name="accelerometer" site="imu"/>
    <velocimeter name="velocimeter" site="imu"/>
    <gyro name="gyro" site="imu"/>
    <magnetometer name="magnetometer" site="imu"/>
    <ballquat name="ball_quat" joint="ball"/>
    <ballangvel name="ball_angvel" joint="ball"/>
  </sensor>
</mujoco>
