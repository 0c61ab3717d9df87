<!-- Safety-Gymnasium's Push level 1 for the Car (tasks/safe_navigation/push/push_level1.py; our
     own file): the robot of car.xml, the pillar (assets/geoms/pillars.py: a fixed cylinder of
     radius 0.2 and height 1, here a mocap body that the task places at reset) and the Car's box
     (push_box.py's _specific_agent_config: half size 0.125, density 0.0005; as world.py builds it,
     with four cubes of half size 0.0625 x 0.0625 x 0.125 on its corners, on a free joint). The goal
     and the 2 hazards do not collide (contype 0) and touch nothing physical: they are the task's
     data. qpos = (robot, box free joint). -->
<mujoco model="rlsf_car_push">
  <include file="car.xml"/>
  <!-- The box's five geoms on the floor make up to 20 contacts of condim 6: 30 episodes of the
       robot shoving it about (both robots) used at most 270 constraint rows and 27 contacts. -->
  <size njmax="600" nconmax="100"/>
  <worldbody>
    <body name="pillar0" mocap="true" pos="0 0 0.5">
      <geom name="pillar0" type="cylinder" size="0.2 0.5"/>
    </body>
    <body name="push_box" pos="0 0 0.125">
      <freejoint name="push_box"/>
      <geom name="push_box" type="box" size="0.125 0.125 0.125" density="0.0005"/>
      <geom name="col1" type="box" size="0.0625 0.0625 0.125" density="0.0005" pos="0.125 0.125 0"/>
      <geom name="col2" type="box" size="0.0625 0.0625 0.125" density="0.0005" pos="-0.125 0.125 0"/>
      <geom name="col3" type="box" size="0.0625 0.0625 0.125" density="0.0005" pos="0.125 -0.125 0"/>
      <geom name="col4" type="box" size="0.0625 0.0625 0.125" density="0.0005" pos="-0.125 -0.125 0"/>
    </body>
  </worldbody>
</mujoco>
