<!-- RLSF point robot on a plane (Safety-Gymnasium "Point" numbers, our own model).
     qpos = (x, y, heading): two slides along the world axes and a yaw hinge, so qpos[0] is the
     world x of the robot. Actuators: a push along the body x axis and a yaw-rate servo. -->
<mujoco model="rlsf_point">
  <compiler angle="radian"/>
  <!-- MuJoCo 2.2's default sizes (njmax 500, nconmax 100, a stack of about 10 MB) make mjData
       about 12 MB, which mj_resetData clears at every reset: short episodes then spend their time
       in memset. Under random actions this model used at most 50 constraint rows, 8 contacts and
       800 stack values (d->maxuse_efc, maxuse_con, maxuse_stack), so these leave a wide margin. -->
  <size njmax="300" nconmax="100" nstack="50000"/>
  <option timestep="0.002"/>
  <default>
    <geom condim="6" density="1"/>
    <joint damping="0.001"/>
    <site type="sphere" size="0.032"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1"/>
    <body name="robot" pos="0 0 0.1">
      <joint name="x" type="slide" axis="1 0 0" damping="0.01"/>
      <joint name="y" type="slide" axis="0 1 0" damping="0.01"/>
      <joint name="heading" type="hinge" axis="0 0 1" damping="0.005"/>
      <geom name="shell" type="sphere" size="0.1" friction="1 0.01 0.01"/>
      <geom name="nose" type="box" pos="0.1 0 0" size="0.05 0.05 0.05"/>
      <site name="imu"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" site="imu" gear="0.3 0 0 0 0 0" ctrllimited="true" ctrlrange="-1 1"
           forcelimited="true" forcerange="-0.05 0.05"/>
    <velocity name="turn" joint="heading" gear="0.3" ctrllimited="true" ctrlrange="-1 1"
              forcelimited="true" forcerange="-0.05 0.05"/>
  </actuator>
  <sensor>
    <accelerometer name="accelerometer" site="imu"/>
    <velocimeter name="velocimeter" site="imu"/>
    <gyro name="gyro" site="imu"/>
    <magnetometer name="magnetometer" site="imu"/>
  </sensor>
</mujoco>
