# Threshold-bonus tuning (RLSF_SPEC corollary 1): the learnt cost over-estimates the true one
# (bias_estimate in metrics.csv), so RLSF constrained by c_max is over-conservative; a bonus delta
# on the learner's limit (c_max + delta) offsets it. This sweeps delta on pendulum_constrained
# (c_max 5, trajectory segments of 10 states) with 3 seeds; the export plots the final return
# against the violation rate, one point a delta.
#   build/rlsf sweep --config configs/sweeps/threshold_bonus.yaml --jobs 2 --out runs/threshold_bonus
#   build/rlsf export --runs runs/threshold_bonus --notebook runs/threshold_bonus.ipynb \
#     --plots runs/threshold_bonus_plots
sweep:
  config: ../pendulum_constrained_rlsf.yaml
  grid:
    constraint.threshold_bonus: [0.0, 1.0, 2.0, 4.0, 8.0]
  seeds: 3
  set: [run.iterations=150, run.checkpoint_every_iterations=0]
