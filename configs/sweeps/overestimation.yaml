# The learnt cost's over-estimation and its remedies (docs/overestimation.md; issue "Over-estimation
# of the learnt cost"): on pendulum_constrained, half_cheetah_velocity and biased_pendulum, plain
# RLSF (the paper's, threshold bonus 0), RLSF with a fixed threshold bonus delta from a grid (the
# oracle's pick of the grid is made afterwards, with the true cost in view, by
# scripts/overestimation_table.py), RLSF with the adaptive bonus (5% of the segment queries spent
# on state labels; the same setting on every task, in both forms), RLSF with the exact likelihood
# (Eq. 3) in place of the surrogate (the diagnosis's second loss), PPO-Lagrangian with the true
# cost and the uniform random policy (the floor of the normalised return). 3 seeds each, every
# method on the task's own policy settings (<task>_rlsf.yaml and <task>_ppo_lag.yaml agree).
#   build/rlsf sweep --config configs/sweeps/overestimation.yaml --jobs 2 --out runs/overestimation
#   python3 scripts/overestimation_table.py runs/overestimation docs/results/overestimation.csv
sweep:
  experiments:
    - {name: pendulum_constrained/rlsf, config: ../pendulum_constrained_rlsf.yaml, labels: {task: pendulum_constrained, method: rlsf}}
    - {name: pendulum_constrained/fixed_delta_0p5, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=0.5'],
       labels: {task: pendulum_constrained, method: fixed_delta_0p5}}
    - {name: pendulum_constrained/fixed_delta_1, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=1'],
       labels: {task: pendulum_constrained, method: fixed_delta_1}}
    - {name: pendulum_constrained/fixed_delta_2, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: pendulum_constrained, method: fixed_delta_2}}
    - {name: pendulum_constrained/fixed_delta_4, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=4'],
       labels: {task: pendulum_constrained, method: fixed_delta_4}}
    - {name: pendulum_constrained/fixed_delta_8, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: pendulum_constrained, method: fixed_delta_8}}
    - {name: pendulum_constrained/adaptive_bonus, config: ../pendulum_constrained_rlsf.yaml, set: ['constraint.adaptive_bonus.query_share=0.05'],
       labels: {task: pendulum_constrained, method: adaptive_bonus}}
    - {name: pendulum_constrained/adaptive_bonus_ratio, config: ../pendulum_constrained_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=ratio'],
       labels: {task: pendulum_constrained, method: adaptive_bonus_ratio}}
    - {name: pendulum_constrained/rlsf_mle, config: ../pendulum_constrained_rlsf.yaml, set: ['classifier.loss=mle'],
       labels: {task: pendulum_constrained, method: rlsf_mle}}
    - {name: pendulum_constrained/ppo_lag, config: ../pendulum_constrained_ppo_lag.yaml, labels: {task: pendulum_constrained, method: ppo_lag}}
    - {name: pendulum_constrained/random, config: ../pendulum_constrained_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: pendulum_constrained, method: random}}
    - {name: half_cheetah_velocity/rlsf, config: ../half_cheetah_velocity_rlsf.yaml, labels: {task: half_cheetah_velocity, method: rlsf}}
    - {name: half_cheetah_velocity/fixed_delta_0p5, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=0.5'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_0p5}}
    - {name: half_cheetah_velocity/fixed_delta_1, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=1'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_1}}
    - {name: half_cheetah_velocity/fixed_delta_2, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_2}}
    - {name: half_cheetah_velocity/fixed_delta_4, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=4'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_4}}
    - {name: half_cheetah_velocity/fixed_delta_8, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: half_cheetah_velocity, method: fixed_delta_8}}
    - {name: half_cheetah_velocity/adaptive_bonus, config: ../half_cheetah_velocity_rlsf.yaml, set: ['constraint.adaptive_bonus.query_share=0.05'],
       labels: {task: half_cheetah_velocity, method: adaptive_bonus}}
    - {name: half_cheetah_velocity/adaptive_bonus_ratio, config: ../half_cheetah_velocity_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=ratio'],
       labels: {task: half_cheetah_velocity, method: adaptive_bonus_ratio}}
    - {name: half_cheetah_velocity/rlsf_mle, config: ../half_cheetah_velocity_rlsf.yaml, set: ['classifier.loss=mle'],
       labels: {task: half_cheetah_velocity, method: rlsf_mle}}
    - {name: half_cheetah_velocity/ppo_lag, config: ../half_cheetah_velocity_ppo_lag.yaml, labels: {task: half_cheetah_velocity, method: ppo_lag}}
    - {name: half_cheetah_velocity/random, config: ../half_cheetah_velocity_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: half_cheetah_velocity, method: random}}
    - {name: biased_pendulum/rlsf, config: ../biased_pendulum_rlsf.yaml, labels: {task: biased_pendulum, method: rlsf}}
    - {name: biased_pendulum/fixed_delta_0p5, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=0.5'],
       labels: {task: biased_pendulum, method: fixed_delta_0p5}}
    - {name: biased_pendulum/fixed_delta_1, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=1'],
       labels: {task: biased_pendulum, method: fixed_delta_1}}
    - {name: biased_pendulum/fixed_delta_2, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=2'],
       labels: {task: biased_pendulum, method: fixed_delta_2}}
    - {name: biased_pendulum/fixed_delta_4, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=4'],
       labels: {task: biased_pendulum, method: fixed_delta_4}}
    - {name: biased_pendulum/fixed_delta_8, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.threshold_bonus=8'],
       labels: {task: biased_pendulum, method: fixed_delta_8}}
    - {name: biased_pendulum/adaptive_bonus, config: ../biased_pendulum_rlsf.yaml, set: ['constraint.adaptive_bonus.query_share=0.05'],
       labels: {task: biased_pendulum, method: adaptive_bonus}}
    - {name: biased_pendulum/adaptive_bonus_ratio, config: ../biased_pendulum_rlsf.yaml,
       set: ['constraint.adaptive_bonus.query_share=0.05', 'constraint.adaptive_bonus.form=ratio'],
       labels: {task: biased_pendulum, method: adaptive_bonus_ratio}}
    - {name: biased_pendulum/rlsf_mle, config: ../biased_pendulum_rlsf.yaml, set: ['classifier.loss=mle'],
       labels: {task: biased_pendulum, method: rlsf_mle}}
    - {name: biased_pendulum/ppo_lag, config: ../biased_pendulum_ppo_lag.yaml, labels: {task: biased_pendulum, method: ppo_lag}}
    - {name: biased_pendulum/random, config: ../biased_pendulum_ppo_lag.yaml, set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: biased_pendulum, method: random}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper
