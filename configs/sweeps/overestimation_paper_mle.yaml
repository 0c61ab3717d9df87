# The over-estimation's diagnosis with the exact likelihood (Eq. 3, classifier.loss: mle) in the
# loop, on the paper table's tuned settings and the tasks of
# configs/sweeps/overestimation_paper.yaml
# (pendulum_constrained's ran in configs/sweeps/overestimation.yaml, whose config has not changed).
# Slow: the exact likelihood's minibatch counts segments (8,192 segments of 50 steps), so a run
# takes 5 to 15 times the surrogate's (half_cheetah_velocity 7.5 to 10.5 minutes on one core).
#   build/rlsf sweep --config configs/sweeps/overestimation_paper_mle.yaml --jobs 2 \
#     --out runs/overestimation_paper_mle
#   python3 scripts/overestimation_diagnosis.py runs/overestimation_paper_mle TASK rlsf_mle
sweep:
  experiments:
    - {name: biased_pendulum/rlsf_mle, config: ../biased_pendulum_rlsf.yaml,
       labels: {task: biased_pendulum, method: rlsf_mle}}
    - {name: blocked_swimmer/rlsf_mle, config: ../blocked_swimmer_rlsf.yaml,
       labels: {task: blocked_swimmer, method: rlsf_mle}}
    - {name: half_cheetah_velocity/rlsf_mle, config: ../half_cheetah_velocity_rlsf.yaml,
       labels: {task: half_cheetah_velocity, method: rlsf_mle}}
    - {name: point_goal/rlsf_mle, config: ../point_goal_rlsf.yaml,
       labels: {task: point_goal, method: rlsf_mle}}
    - {name: car_circle/rlsf_mle, config: ../car_circle_rlsf.yaml,
       labels: {task: car_circle, method: rlsf_mle}}
    - {name: point_push/rlsf_mle, config: ../point_push_rlsf.yaml,
       labels: {task: point_push, method: rlsf_mle}}
    - {name: car_goal/rlsf_mle, config: ../car_goal_rlsf.yaml,
       labels: {task: car_goal, method: rlsf_mle}}
  seeds: 3
  set: [classifier.loss=mle, run.checkpoint_every_iterations=10]
  table: paper
