# The Box2D stand-ins against the MuJoCo Goal and Push tasks (issue "Tasks faithful to the authors'
# and Safety-Gymnasium's definitions", item 1): PPO-Lagrangian (a trained policy) and the uniform
# random policy on point_goal_box2d, car_goal_box2d, point_push_box2d and car_push_box2d, each on
# its MuJoCo task's tuned PPO-Lagrangian config (configs/<task>_ppo_lag.yaml: the same networks,
# update, multiplier, cost limit and 800,000 env steps; only env.name differs). The MuJoCo rows are
# the paper table's (docs/results/paper_table.csv, methods ppo_lag and random). 3 seeds.
#   build/rlsf sweep --config configs/sweeps/box2d_vs_mujoco.yaml --jobs 2 --out runs/box2d_vs_mujoco
sweep:
  experiments:
    - {name: point_goal_box2d/ppo_lag, config: ../point_goal_ppo_lag.yaml,
       set: ['env.name=point_goal_box2d'], labels: {task: point_goal_box2d, method: ppo_lag}}
    - {name: point_goal_box2d/random, config: ../point_goal_ppo_lag.yaml,
       set: ['env.name=point_goal_box2d', 'algorithm=random', 'run.iterations=10'],
       labels: {task: point_goal_box2d, method: random}}
    - {name: car_goal_box2d/ppo_lag, config: ../car_goal_ppo_lag.yaml,
       set: ['env.name=car_goal_box2d'], labels: {task: car_goal_box2d, method: ppo_lag}}
    - {name: car_goal_box2d/random, config: ../car_goal_ppo_lag.yaml,
       set: ['env.name=car_goal_box2d', 'algorithm=random', 'run.iterations=10'],
       labels: {task: car_goal_box2d, method: random}}
    - {name: point_push_box2d/ppo_lag, config: ../point_push_ppo_lag.yaml,
       set: ['env.name=point_push_box2d'], labels: {task: point_push_box2d, method: ppo_lag}}
    - {name: point_push_box2d/random, config: ../point_push_ppo_lag.yaml,
       set: ['env.name=point_push_box2d', 'algorithm=random', 'run.iterations=10'],
       labels: {task: point_push_box2d, method: random}}
    - {name: car_push_box2d/ppo_lag, config: ../car_push_ppo_lag.yaml,
       set: ['env.name=car_push_box2d'], labels: {task: car_push_box2d, method: ppo_lag}}
    - {name: car_push_box2d/random, config: ../car_push_ppo_lag.yaml,
       set: ['env.name=car_push_box2d', 'algorithm=random', 'run.iterations=10'],
       labels: {task: car_push_box2d, method: random}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper  # paper_table.csv: task (the *_box2d names), method (ppo_lag, random), seed, ...
