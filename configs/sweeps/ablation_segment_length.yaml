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
    - {name: point_circle, config: ../point_circle_rlsf.yaml, labels: {task: point_circle}}
    - {name: half_cheetah_velocity, config: ../half_cheetah_velocity_rlsf.yaml, labels: {task: half_cheetah_velocity}}
    - {name: point_goal, config: ../point_goal_rlsf.yaml, labels: {task: point_goal}}
  grid:
    feedback.segment_length: [1, 10, 50, 0]
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
