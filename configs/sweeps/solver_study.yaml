# Solver study: the classifier fit (Adam's minibatch schedule, or a full-batch L-BFGS / interior-point
# solve of the same problem) crossed with the policy update's form (minibatch Adam, or full-batch
# L-BFGS on the clipped penalised objective with a KL guard), on pendulum_constrained with 2 seeds.
# The export plots the wall time against the final return, one point a cell.
#   build/rlsf sweep --config configs/sweeps/solver_study.yaml --jobs 2 --out runs/solver_study
#   build/rlsf export --runs runs/solver_study --notebook runs/solver_study.ipynb \
#     --plots runs/solver_study_plots
sweep:
  config: ../pendulum_constrained_rlsf.yaml
  grid:
    classifier.solver: [adam, ceres-lbfgs, nlopt-lbfgs, ipopt]
    update.solver: [adam, nlopt-lbfgs]
  seeds: 2
  set: [run.iterations=30, run.checkpoint_every_iterations=0, classifier.steps=100,
        update.solver_options.max_iterations=20]
