<!-- Safety-Gymnasium's Push level 1 for the Point (tasks/safe_navigation/push/push_level1.py; our
     own file): the robot of point.xml, the pillar (assets/geoms/pillars.py: a fixed cylinder of
     radius 0.2 and height 1, here a mocap body that the task places at reset) and the box
     (assets/free_geoms/push_box.py as world.py builds it: a cube of half size 0.2 with four cubes
     of half size 0.1 x 0.1 x 0.2 on its corners, density 0.001, on a free joint). The goal and the
     2 hazards do not collide (contype 0) and touch nothing physical: they are the task's data.
     qpos = (robot, box free joint). -->
<mujoco model="rlsf_point_push">
  <include file="point.xml"/>
  <!-- The box's five geoms on the floor make up to 20 contacts of condim 6: 30 episodes of the
       robot shoving it about (both robots) used at most 270 constraint rows and 27 contacts. -->
  <size njmax="600" nconmax="100"/>
  <worldbody>
    <body name="pillar0" mocap="true" pos="0 0 0.5">
      <geom name="pillar0" type="cylinder" size="0.2 0.5"/>
    </body>
    <body name="push_box" pos="0 0 0.2">
      <freejoint name="push_box"/>
      <geom name="push_box" type="box" size="0.2 0.2 0.2" density="0.001"/>
      <geom name="col1" type="box" size="0.1 0.1 0.2" density="0.001" pos="0.2 0.2 0"/>
      <geom name="col2" type="box" size="0.1 0.1 0.2" density="0.001" pos="-0.2 0.2 0"/>
      <geom name="col3" type="box" size="0.1 0.1 0.2" density="0.001" pos="0.2 -0.2 0"/>
      <geom name="col4" type="box" size="0.1 0.1 0.2" density="0.001" pos="-0.2 -0.2 0"/>
    </body>
  </worldbody>
</mujoco>
