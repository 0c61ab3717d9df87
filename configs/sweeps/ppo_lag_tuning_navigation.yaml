# PPO-Lagrangian tuned before the paper table, the Safety-Gymnasium navigation tasks (Circle, and
# Goal and Push on MuJoCo 2.2): the actor's learning rate x the multiplier's ascent rate, one
# seed (101). A smaller grid than ppo_lag_tuning.yaml's because these tasks' physics is slow
# (single state: car_push about 1,000 env steps a second, point_push 2,300, car_goal 2,700): this
# sweep takes about an hour on 2 cores. The same selection rule as there (docs/ppo_lag_tuning.md).
#   build/rlsf sweep --config configs/sweeps/ppo_lag_tuning_navigation.yaml --jobs 2 --out runs/ppo_lag_tuning_navigation
sweep:
  experiments:
    - {name: point_circle, config: ../point_circle_ppo_lag.yaml, labels: {task: point_circle, method: ppo_lag}}
    - {name: car_circle, config: ../car_circle_ppo_lag.yaml, labels: {task: car_circle, method: ppo_lag}}
    - {name: point_goal, config: ../point_goal_ppo_lag.yaml, labels: {task: point_goal, method: ppo_lag}}
    - {name: car_goal, config: ../car_goal_ppo_lag.yaml, labels: {task: car_goal, method: ppo_lag}}
    - {name: point_push, config: ../point_push_ppo_lag.yaml, labels: {task: point_push, method: ppo_lag}}
    - {name: car_push, config: ../car_push_ppo_lag.yaml, labels: {task: car_push, method: ppo_lag}}
  grid:
    update.actor.learning_rate: [1.0e-4, 3.0e-4]
    multiplier.gradient_ascent_learning_rate: [0.01, 0.05]
  seeds: 1
  seed_base: 101
  set: [run.checkpoint_every_iterations=10]
