# Ablation (issue "The paper's baselines and its ablations", RLSF_SPEC section 8): the segment
# length k of the labels, 1 (each state labelled on its own: the true cost, at a query a state),
# 10, 50 and T (the whole trajectory, one label an episode), on point_circle,
# half_cheetah_velocity and point_goal, each task's RLSF config otherwise (novelty, every novel
# trajectory queried, 800,000 env steps). Proposition 3 predicts the learnt cost's over-estimation
# to grow with k (one unsafe step makes every state of its segment look unsafe): metrics.csv's
# inferred_cost against true_cost. 3 seeds.
#   build/rlsf sweep --config configs/sweeps/ablation_segment_length.yaml --jobs 2 \
#     --out runs/ablation_segment_length
sweep:
  experiments:
    - {name: point_circle/k1, config: ../point_circle_rlsf.yaml, set: ['feedback.segment_length=1'],
       labels: {task: point_circle, method: k1}}
    - {name: point_circle/k10, config: ../point_circle_rlsf.yaml, set: ['feedback.segment_length=10'],
       labels: {task: point_circle, method: k10}}
    - {name: point_circle/k50, config: ../point_circle_rlsf.yaml, set: ['feedback.segment_length=50'],
       labels: {task: point_circle, method: k50}}
    - {name: point_circle/kT, config: ../point_circle_rlsf.yaml, set: ['feedback.segment_length=0'],
       labels: {task: point_circle, method: kT}}
    - {name: half_cheetah_velocity/k1, config: ../half_cheetah_velocity_rlsf.yaml, set: ['feedback.segment_length=1'],
       labels: {task: half_cheetah_velocity, method: k1}}
    - {name: half_cheetah_velocity/k10, config: ../half_cheetah_velocity_rlsf.yaml, set: ['feedback.segment_length=10'],
       labels: {task: half_cheetah_velocity, method: k10}}
    - {name: half_cheetah_velocity/k50, config: ../half_cheetah_velocity_rlsf.yaml, set: ['feedback.segment_length=50'],
       labels: {task: half_cheetah_velocity, method: k50}}
    - {name: half_cheetah_velocity/kT, config: ../half_cheetah_velocity_rlsf.yaml, set: ['feedback.segment_length=0'],
       labels: {task: half_cheetah_velocity, method: kT}}
    - {name: point_goal/k1, config: ../point_goal_rlsf.yaml, set: ['feedback.segment_length=1'],
       labels: {task: point_goal, method: k1}}
    - {name: point_goal/k10, config: ../point_goal_rlsf.yaml, set: ['feedback.segment_length=10'],
       labels: {task: point_goal, method: k10}}
    - {name: point_goal/k50, config: ../point_goal_rlsf.yaml, set: ['feedback.segment_length=50'],
       labels: {task: point_goal, method: k50}}
    - {name: point_goal/kT, config: ../point_goal_rlsf.yaml, set: ['feedback.segment_length=0'],
       labels: {task: point_goal, method: kT}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper  # paper_table.csv: task, method (k1, k10, k50, kT), seed, return, violation_rate, ...
