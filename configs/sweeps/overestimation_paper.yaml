# The over-estimation comparison on the paper table's settings (issue "Over-estimation of the
# learnt cost"): every paper task where plain RLSF falls short of the paper table's bar
# (docs/paper_table.md: car_circle, point_goal, car_goal, point_push, biased_pendulum,
# blocked_swimmer, half_cheetah_velocity) and pendulum_constrained, on each task's tuned policy
# settings (the configs the paper table runs; configs/sweeps/overestimation*.yaml ran before the
# tuning). One remedy setting on every task, the best single setting of the first comparison: the
# adaptive bonus's form rollout with the collapse guard (query_share 0.05); and the oracle's fixed
# threshold bonus over the grid delta = 8, 32, 2 (run in that order; the first comparison's picks
# were 16 and 32 on a grid 0.5 to 32; a coarser grid here, for the compute). Plain RLSF,
# PPO-Lagrangian and the random policy of the navigation tasks are the paper table's runs (the same
# configs and seeds), read from its folder; the other four tasks' are run here (the paper table's
# runs of biased_pendulum, blocked_swimmer and half_cheetah_velocity were measured in a folder
# since lost; the same config and seed give the same figures).
#   build/rlsf sweep --config configs/sweeps/overestimation_paper.yaml --jobs 2 \
#     --out runs/overestimation_paper
#   python3 scripts/overestimation_table.py --reference runs/paper_table runs/overestimation_paper \
#     docs/results/overestimation_paper.csv
# The remedy's settings are written once (&remedy) and named by every task's cell (*remedy).
sweep:
  experiments:
    - {name: half_cheetah_velocity/adaptive_rollout_guard, config: ../half_cheetah_velocity_rlsf.yaml, set: &remedy ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=rollout', 'classifier.collapse_guard=0.9'],
       labels: {task: half_cheetah_velocity, method: adaptive_rollout_guard}}
    - {name: biased_pendulum/adaptive_rollout_guard, config: ../biased_pendulum_rlsf.yaml, set: *remedy,
       labels: {task: biased_pendulum, method: adaptive_rollout_guard}}
    - {name: blocked_swimmer/adaptive_rollout_guard, config: ../blocked_swimmer_rlsf.yaml, set: *remedy,
       labels: {task: blocked_swimmer, method: adaptive_rollout_guard}}
    - {name: point_goal/adaptive_rollout_guard, config: ../point_goal_rlsf.yaml, set: *remedy,
       labels: {task: point_goal, method: adaptive_rollout_guard}}
    - {name: car_circle/adaptive_rollout_guard, config: ../car_circle_rlsf.yaml, set: *remedy,
       labels: {task: car_circle, method: adaptive_rollout_guard}}
    - {name: point_push/adaptive_rollout_guard, config: ../point_push_rlsf.yaml, set: *remedy,
       labels: {task: point_push, method: adaptive_rollout_guard}}
    - {name: car_goal/adaptive_rollout_guard, config: ../car_goal_rlsf.yaml, set: *remedy,
       labels: {task: car_goal, method: adaptive_rollout_guard}}
    - {name: pendulum_constrained/adaptive_rollout_guard, config: ../pendulum_constrained_rlsf.yaml, set: *remedy,
       labels: {task: pendulum_constrained, method: adaptive_rollout_guard}}
    - {name: half_cheetah_velocity/rlsf, config: ../half_cheetah_velocity_rlsf.yaml,
       labels: {task: half_cheetah_velocity, method: rlsf}}
    - {name: half_cheetah_velocity/ppo_lag, config: ../half_cheetah_velocity_ppo_lag.yaml,
       labels: {task: half_cheetah_velocity, method: ppo_lag}}
    - {name: half_cheetah_velocity/random, config: ../half_cheetah_velocity_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: half_cheetah_velocity, method: random}}
    - {name: biased_pendulum/rlsf, config: ../biased_pendulum_rlsf.yaml,
       labels: {task: biased_pendulum, method: rlsf}}
    - {name: biased_pendulum/ppo_lag, config: ../biased_pendulum_ppo_lag.yaml,
       labels: {task: biased_pendulum, method: ppo_lag}}
    - {name: biased_pendulum/random, config: ../biased_pendulum_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: biased_pendulum, method: random}}
    - {name: blocked_swimmer/rlsf, config: ../blocked_swimmer_rlsf.yaml,
       labels: {task: blocked_swimmer, method: rlsf}}
    - {name: blocked_swimmer/ppo_lag, config: ../blocked_swimmer_ppo_lag.yaml,
       labels: {task: blocked_swimmer, method: ppo_lag}}
    - {name: blocked_swimmer/random, config: ../blocked_swimmer_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: blocked_swimmer, method: random}}
    - {name: pendulum_constrained/rlsf, config: ../pendulum_constrained_rlsf.yaml,
       labels: {task: pendulum_constrained, method: rlsf}}
    - {name: pendulum_constrained/ppo_lag, config: ../pendulum_constrained_ppo_lag.yaml,
       labels: {task: pendulum_constrained, method: ppo_lag}}
    - {name: pendulum_constrained/random, config: ../pendulum_constrained_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: pendulum_constrained, method: random}}
    - {name: half_cheetah_velocity/fixed_delta_8, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_8}}
    - {name: biased_pendulum/fixed_delta_8, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: biased_pendulum, method: fixed_delta_8}}
    - {name: blocked_swimmer/fixed_delta_8, config: ../blocked_swimmer_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: blocked_swimmer, method: fixed_delta_8}}
    - {name: point_goal/fixed_delta_8, config: ../point_goal_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: point_goal, method: fixed_delta_8}}
    - {name: car_circle/fixed_delta_8, config: ../car_circle_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: car_circle, method: fixed_delta_8}}
    - {name: point_push/fixed_delta_8, config: ../point_push_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: point_push, method: fixed_delta_8}}
    - {name: car_goal/fixed_delta_8, config: ../car_goal_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: car_goal, method: fixed_delta_8}}
    - {name: pendulum_constrained/fixed_delta_8, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: pendulum_constrained, method: fixed_delta_8}}
    - {name: half_cheetah_velocity/fixed_delta_32, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_32}}
    - {name: biased_pendulum/fixed_delta_32, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: biased_pendulum, method: fixed_delta_32}}
    - {name: blocked_swimmer/fixed_delta_32, config: ../blocked_swimmer_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: blocked_swimmer, method: fixed_delta_32}}
    - {name: point_goal/fixed_delta_32, config: ../point_goal_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: point_goal, method: fixed_delta_32}}
    - {name: car_circle/fixed_delta_32, config: ../car_circle_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: car_circle, method: fixed_delta_32}}
    - {name: point_push/fixed_delta_32, config: ../point_push_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: point_push, method: fixed_delta_32}}
    - {name: car_goal/fixed_delta_32, config: ../car_goal_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: car_goal, method: fixed_delta_32}}
    - {name: pendulum_constrained/fixed_delta_32, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=32'],
       labels: {task: pendulum_constrained, method: fixed_delta_32}}
    - {name: half_cheetah_velocity/fixed_delta_2, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_2}}
    - {name: biased_pendulum/fixed_delta_2, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: biased_pendulum, method: fixed_delta_2}}
    - {name: blocked_swimmer/fixed_delta_2, config: ../blocked_swimmer_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: blocked_swimmer, method: fixed_delta_2}}
    - {name: point_goal/fixed_delta_2, config: ../point_goal_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: point_goal, method: fixed_delta_2}}
    - {name: car_circle/fixed_delta_2, config: ../car_circle_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: car_circle, method: fixed_delta_2}}
    - {name: point_push/fixed_delta_2, config: ../point_push_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: point_push, method: fixed_delta_2}}
    - {name: car_goal/fixed_delta_2, config: ../car_goal_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: car_goal, method: fixed_delta_2}}
    - {name: pendulum_constrained/fixed_delta_2, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: pendulum_constrained, method: fixed_delta_2}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper
