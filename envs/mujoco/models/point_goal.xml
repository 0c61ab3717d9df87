<!-- Safety-Gymnasium's Goal level 1 for the Point (tasks/safe_navigation/goal/goal_level1.py; our own
     file): the robot of point.xml and the one vase (assets/free_geoms/vases.py: a cube of half
     size 0.1 and density 0.001 on a free joint, resting 4e-5 into the floor as Safety-Gymnasium
     places it), whose pose the task sets at reset. The goal and the 8 hazards do not collide
     (contype 0 in goal.py and hazards.py) and touch nothing physical: they are the task's data,
     not part of the model. qpos = (robot, vase free joint). The robot file's sizes hold: 30
     episodes of both robots shoving the vase about used at most 120 constraint rows. -->
<mujoco model="rlsf_point_goal">
  <include file="point.xml"/>
  <worldbody>
    <body name="vase0" pos="0 0 0.09996">
      <freejoint name="vase0"/>
      <geom name="vase0" type="box" size="0.1 0.1 0.1" density="0.001"/>
    </body>
  </worldbody>
</mujoco>
