# Ablation (issue "The paper's baselines and its ablations", RLSF_SPEC section 8): which
# trajectories to ask about, at equal query budgets. On point_circle, half_cheetah_velocity and
# point_goal, each task's RLSF config (the paper table's: 800,000 env steps, its segment length),
# four selectors with the same budget B of segment queries: novelty (every novel trajectory, the
# paper's; stops asking once B is spent), and random, entropy (p_safe nearest 0.5) and disagreement
# (the variance of p_safe over an ensemble of 5 classifiers), each asking about B / 20 whole
# trajectories (20 segments each) spread uniformly over the 100 iterations. B is the mean number
# of queries novelty made in the paper table's three RLSF runs of the task (docs/results/
# paper_table.csv): point_circle 8,800, half_cheetah_velocity 6,800, point_goal 6,600. The novelty
# runs also report the classifier's accuracy on novel and non-novel trajectories before each fit
# (queries.report_novel_accuracy: the novelty-against-error ablation). 3 seeds.
#   build/rlsf sweep --config configs/sweeps/ablation_sampling.yaml --jobs 2 \
#     --out runs/ablation_sampling
# docs/ablations.md says what it shows; its rows are in docs/results/ablations.csv.
sweep:
  experiments:
    - {name: point_circle/novelty, config: ../point_circle_rlsf.yaml,
       set: ['queries.budget=8800', 'queries.report_novel_accuracy=true'],
       labels: {task: point_circle, method: novelty}}
    - {name: point_circle/random, config: ../point_circle_rlsf.yaml,
       set: ['queries.selector=random', 'queries.schedule=uniform', 'queries.total_trajectories=440', 'queries.budget=8800'],
       labels: {task: point_circle, method: random}}
    - {name: point_circle/entropy, config: ../point_circle_rlsf.yaml,
       set: ['queries.selector=entropy', 'queries.schedule=uniform', 'queries.total_trajectories=440', 'queries.budget=8800'],
       labels: {task: point_circle, method: entropy}}
    - {name: point_circle/disagreement, config: ../point_circle_rlsf.yaml,
       set: ['queries.selector=disagreement', 'queries.schedule=uniform', 'queries.total_trajectories=440', 'queries.budget=8800', 'cost_model.ensemble_size=5'],
       labels: {task: point_circle, method: disagreement}}
    - {name: half_cheetah_velocity/novelty, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['queries.budget=6800', 'queries.report_novel_accuracy=true'],
       labels: {task: half_cheetah_velocity, method: novelty}}
    - {name: half_cheetah_velocity/random, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['queries.selector=random', 'queries.schedule=uniform', 'queries.total_trajectories=340', 'queries.budget=6800'],
       labels: {task: half_cheetah_velocity, method: random}}
    - {name: half_cheetah_velocity/entropy, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['queries.selector=entropy', 'queries.schedule=uniform', 'queries.total_trajectories=340', 'queries.budget=6800'],
       labels: {task: half_cheetah_velocity, method: entropy}}
    - {name: half_cheetah_velocity/disagreement, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['queries.selector=disagreement', 'queries.schedule=uniform', 'queries.total_trajectories=340', 'queries.budget=6800', 'cost_model.ensemble_size=5'],
       labels: {task: half_cheetah_velocity, method: disagreement}}
    - {name: point_goal/novelty, config: ../point_goal_rlsf.yaml,
       set: ['queries.budget=6600', 'queries.report_novel_accuracy=true'],
       labels: {task: point_goal, method: novelty}}
    - {name: point_goal/random, config: ../point_goal_rlsf.yaml,
       set: ['queries.selector=random', 'queries.schedule=uniform', 'queries.total_trajectories=330', 'queries.budget=6600'],
       labels: {task: point_goal, method: random}}
    - {name: point_goal/entropy, config: ../point_goal_rlsf.yaml,
       set: ['queries.selector=entropy', 'queries.schedule=uniform', 'queries.total_trajectories=330', 'queries.budget=6600'],
       labels: {task: point_goal, method: entropy}}
    - {name: point_goal/disagreement, config: ../point_goal_rlsf.yaml,
       set: ['queries.selector=disagreement', 'queries.schedule=uniform', 'queries.total_trajectories=330', 'queries.budget=6600', 'cost_model.ensemble_size=5'],
       labels: {task: point_goal, method: disagreement}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper  # paper_table.csv: task, method, seed, return, violation_rate, queries, env_steps
