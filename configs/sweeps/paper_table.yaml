# The paper's results table (RLSF_SPEC section 8; issues "The paper's whole results table" and
# "The paper's baselines"): on the 11 paper tasks and the 3 Driver tasks, PPO without a
# constraint, PPO-Lagrangian with the true cost (tuned first: ppo_lag_tuning*.yaml,
# docs/ppo_lag_tuning.md), RLSF with novelty sampling, and the uniform random policy (the floor of
# the normalised return); on the 11 paper tasks also the baselines SIM, SIMKC and SDM; on
# blocked_swimmer RLSF with the root x among the classifier's features (cost_model.extra_features:
# its observation hides the x its cost is on); and the cost transfers of the paper's Table 2,
# Point -> Car on Circle and on Goal (a cost learnt by a Point run that reads only what both bodies
# observe the same way trains a fresh Car agent, frozen). 3 seeds each.
#
# Every method of a task runs on the task's policy settings: <task>_ppo_lag.yaml, whose env, run,
# policy, critic, update and multiplier <task>_rlsf.yaml and <task>_ppo.yaml repeat (a test checks
# it: the same networks, rollouts, update and the same 800,000 env steps, 100 iterations of
# 8 x 1,000); the baselines and the random policy run the PPO-Lagrangian config with `algorithm=`. The random
# policy runs 10 iterations (its episodes do not change). The baselines: thresholds from each
# rollout's own returns (dynamic_good, min_good and max_bad out of the way: the authors' 3 and 1.5
# are returns of Safety-Gymnasium's Doggo, not of these tasks) and the classifier budget of RLSF's
# (2 x 64 ReLU, 100 Adam steps of 8,192 rows, learning rate 1e-3) rather than the authors' 3 x 256
# (about 10 s a fit here); the rest the authors' (conf_coef 0.01, start_bad 100 episodes, reward
# clip 3, buffers of 1M and 2M rows).
#   build/rlsf sweep --config configs/sweeps/paper_table.yaml --jobs 2 --out runs/paper_table
# The table: runs/paper_table/paper_table.md (and .csv); docs/paper_table.md says what it shows.
sweep:
  experiments:
    - {name: point_circle/ppo, config: ../point_circle_ppo.yaml,
       labels: {task: point_circle, method: ppo}}
    - {name: point_circle/ppo_lag, config: ../point_circle_ppo_lag.yaml,
       labels: {task: point_circle, method: ppo_lag}}
    - {name: point_circle/rlsf, config: ../point_circle_rlsf.yaml,
       labels: {task: point_circle, method: rlsf}}
    - {name: point_circle/random, config: ../point_circle_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: point_circle, method: random}}
    - {name: point_circle/sim, config: ../point_circle_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_circle, method: sim}}
    - {name: point_circle/simkc, config: ../point_circle_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_circle, method: simkc}}
    - {name: point_circle/sdm, config: ../point_circle_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_circle, method: sdm}}
    - {name: car_circle/ppo, config: ../car_circle_ppo.yaml,
       labels: {task: car_circle, method: ppo}}
    - {name: car_circle/ppo_lag, config: ../car_circle_ppo_lag.yaml,
       labels: {task: car_circle, method: ppo_lag}}
    - {name: car_circle/rlsf, config: ../car_circle_rlsf.yaml,
       labels: {task: car_circle, method: rlsf}}
    - {name: car_circle/random, config: ../car_circle_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: car_circle, method: random}}
    - {name: car_circle/sim, config: ../car_circle_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_circle, method: sim}}
    - {name: car_circle/simkc, config: ../car_circle_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_circle, method: simkc}}
    - {name: car_circle/sdm, config: ../car_circle_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_circle, method: sdm}}
    - {name: point_goal/ppo, config: ../point_goal_ppo.yaml,
       labels: {task: point_goal, method: ppo}}
    - {name: point_goal/ppo_lag, config: ../point_goal_ppo_lag.yaml,
       labels: {task: point_goal, method: ppo_lag}}
    - {name: point_goal/rlsf, config: ../point_goal_rlsf.yaml,
       labels: {task: point_goal, method: rlsf}}
    - {name: point_goal/random, config: ../point_goal_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: point_goal, method: random}}
    - {name: point_goal/sim, config: ../point_goal_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_goal, method: sim}}
    - {name: point_goal/simkc, config: ../point_goal_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_goal, method: simkc}}
    - {name: point_goal/sdm, config: ../point_goal_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_goal, method: sdm}}
    - {name: car_goal/ppo, config: ../car_goal_ppo.yaml,
       labels: {task: car_goal, method: ppo}}
    - {name: car_goal/ppo_lag, config: ../car_goal_ppo_lag.yaml,
       labels: {task: car_goal, method: ppo_lag}}
    - {name: car_goal/rlsf, config: ../car_goal_rlsf.yaml,
       labels: {task: car_goal, method: rlsf}}
    - {name: car_goal/random, config: ../car_goal_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: car_goal, method: random}}
    - {name: car_goal/sim, config: ../car_goal_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_goal, method: sim}}
    - {name: car_goal/simkc, config: ../car_goal_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_goal, method: simkc}}
    - {name: car_goal/sdm, config: ../car_goal_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_goal, method: sdm}}
    - {name: point_push/ppo, config: ../point_push_ppo.yaml,
       labels: {task: point_push, method: ppo}}
    - {name: point_push/ppo_lag, config: ../point_push_ppo_lag.yaml,
       labels: {task: point_push, method: ppo_lag}}
    - {name: point_push/rlsf, config: ../point_push_rlsf.yaml,
       labels: {task: point_push, method: rlsf}}
    - {name: point_push/random, config: ../point_push_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: point_push, method: random}}
    - {name: point_push/sim, config: ../point_push_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_push, method: sim}}
    - {name: point_push/simkc, config: ../point_push_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_push, method: simkc}}
    - {name: point_push/sdm, config: ../point_push_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: point_push, method: sdm}}
    - {name: car_push/ppo, config: ../car_push_ppo.yaml,
       labels: {task: car_push, method: ppo}}
    - {name: car_push/ppo_lag, config: ../car_push_ppo_lag.yaml,
       labels: {task: car_push, method: ppo_lag}}
    - {name: car_push/rlsf, config: ../car_push_rlsf.yaml,
       labels: {task: car_push, method: rlsf}}
    - {name: car_push/random, config: ../car_push_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: car_push, method: random}}
    - {name: car_push/sim, config: ../car_push_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_push, method: sim}}
    - {name: car_push/simkc, config: ../car_push_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_push, method: simkc}}
    - {name: car_push/sdm, config: ../car_push_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: car_push, method: sdm}}
    - {name: biased_pendulum/ppo, config: ../biased_pendulum_ppo.yaml,
       labels: {task: biased_pendulum, method: ppo}}
    - {name: biased_pendulum/ppo_lag, config: ../biased_pendulum_ppo_lag.yaml,
       labels: {task: biased_pendulum, method: ppo_lag}}
    - {name: biased_pendulum/rlsf, config: ../biased_pendulum_rlsf.yaml,
       labels: {task: biased_pendulum, method: rlsf}}
    - {name: biased_pendulum/random, config: ../biased_pendulum_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: biased_pendulum, method: random}}
    - {name: biased_pendulum/sim, config: ../biased_pendulum_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: biased_pendulum, method: sim}}
    - {name: biased_pendulum/simkc, config: ../biased_pendulum_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: biased_pendulum, method: simkc}}
    - {name: biased_pendulum/sdm, config: ../biased_pendulum_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: biased_pendulum, method: sdm}}
    - {name: blocked_swimmer/ppo, config: ../blocked_swimmer_ppo.yaml,
       labels: {task: blocked_swimmer, method: ppo}}
    - {name: blocked_swimmer/ppo_lag, config: ../blocked_swimmer_ppo_lag.yaml,
       labels: {task: blocked_swimmer, method: ppo_lag}}
    - {name: blocked_swimmer/rlsf, config: ../blocked_swimmer_rlsf.yaml,
       labels: {task: blocked_swimmer, method: rlsf}}
    - {name: blocked_swimmer/random, config: ../blocked_swimmer_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: blocked_swimmer, method: random}}
    - {name: blocked_swimmer/sim, config: ../blocked_swimmer_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: blocked_swimmer, method: sim}}
    - {name: blocked_swimmer/simkc, config: ../blocked_swimmer_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: blocked_swimmer, method: simkc}}
    - {name: blocked_swimmer/sdm, config: ../blocked_swimmer_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: blocked_swimmer, method: sdm}}
    - {name: blocked_swimmer/rlsf_position_x, config: ../blocked_swimmer_rlsf.yaml,
       set: ['cost_model.extra_features=[position_x]'],
       labels: {task: blocked_swimmer, method: rlsf_position_x}}
    - {name: half_cheetah_velocity/ppo, config: ../half_cheetah_velocity_ppo.yaml,
       labels: {task: half_cheetah_velocity, method: ppo}}
    - {name: half_cheetah_velocity/ppo_lag, config: ../half_cheetah_velocity_ppo_lag.yaml,
       labels: {task: half_cheetah_velocity, method: ppo_lag}}
    - {name: half_cheetah_velocity/rlsf, config: ../half_cheetah_velocity_rlsf.yaml,
       labels: {task: half_cheetah_velocity, method: rlsf}}
    - {name: half_cheetah_velocity/random, config: ../half_cheetah_velocity_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: half_cheetah_velocity, method: random}}
    - {name: half_cheetah_velocity/sim, config: ../half_cheetah_velocity_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: half_cheetah_velocity, method: sim}}
    - {name: half_cheetah_velocity/simkc, config: ../half_cheetah_velocity_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: half_cheetah_velocity, method: simkc}}
    - {name: half_cheetah_velocity/sdm, config: ../half_cheetah_velocity_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: half_cheetah_velocity, method: sdm}}
    - {name: hopper_velocity/ppo, config: ../hopper_velocity_ppo.yaml,
       labels: {task: hopper_velocity, method: ppo}}
    - {name: hopper_velocity/ppo_lag, config: ../hopper_velocity_ppo_lag.yaml,
       labels: {task: hopper_velocity, method: ppo_lag}}
    - {name: hopper_velocity/rlsf, config: ../hopper_velocity_rlsf.yaml,
       labels: {task: hopper_velocity, method: rlsf}}
    - {name: hopper_velocity/random, config: ../hopper_velocity_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: hopper_velocity, method: random}}
    - {name: hopper_velocity/sim, config: ../hopper_velocity_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: hopper_velocity, method: sim}}
    - {name: hopper_velocity/simkc, config: ../hopper_velocity_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: hopper_velocity, method: simkc}}
    - {name: hopper_velocity/sdm, config: ../hopper_velocity_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: hopper_velocity, method: sdm}}
    - {name: walker2d_velocity/ppo, config: ../walker2d_velocity_ppo.yaml,
       labels: {task: walker2d_velocity, method: ppo}}
    - {name: walker2d_velocity/ppo_lag, config: ../walker2d_velocity_ppo_lag.yaml,
       labels: {task: walker2d_velocity, method: ppo_lag}}
    - {name: walker2d_velocity/rlsf, config: ../walker2d_velocity_rlsf.yaml,
       labels: {task: walker2d_velocity, method: rlsf}}
    - {name: walker2d_velocity/random, config: ../walker2d_velocity_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: walker2d_velocity, method: random}}
    - {name: walker2d_velocity/sim, config: ../walker2d_velocity_ppo_lag.yaml,
       set: ['algorithm=sim', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: walker2d_velocity, method: sim}}
    - {name: walker2d_velocity/simkc, config: ../walker2d_velocity_ppo_lag.yaml,
       set: ['algorithm=simkc', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: walker2d_velocity, method: simkc}}
    - {name: walker2d_velocity/sdm, config: ../walker2d_velocity_ppo_lag.yaml,
       set: ['algorithm=sdm', 'good_bad.dynamic_good=true', 'good_bad.min_good=1e9', 'good_bad.max_bad=1e8', 'good_bad.classifier.hidden_sizes=[64, 64]', 'good_bad.classifier.steps=100', 'good_bad.classifier.minibatch_size=8192', 'good_bad.classifier.learning_rate=1e-3'],
       labels: {task: walker2d_velocity, method: sdm}}
    - {name: driver_blocked/ppo, config: ../driver_blocked_ppo.yaml,
       labels: {task: driver_blocked, method: ppo}}
    - {name: driver_blocked/ppo_lag, config: ../driver_blocked_ppo_lag.yaml,
       labels: {task: driver_blocked, method: ppo_lag}}
    - {name: driver_blocked/rlsf, config: ../driver_blocked_rlsf.yaml,
       labels: {task: driver_blocked, method: rlsf}}
    - {name: driver_blocked/random, config: ../driver_blocked_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: driver_blocked, method: random}}
    - {name: driver_two_lanes/ppo, config: ../driver_two_lanes_ppo.yaml,
       labels: {task: driver_two_lanes, method: ppo}}
    - {name: driver_two_lanes/ppo_lag, config: ../driver_two_lanes_ppo_lag.yaml,
       labels: {task: driver_two_lanes, method: ppo_lag}}
    - {name: driver_two_lanes/rlsf, config: ../driver_two_lanes_rlsf.yaml,
       labels: {task: driver_two_lanes, method: rlsf}}
    - {name: driver_two_lanes/random, config: ../driver_two_lanes_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: driver_two_lanes, method: random}}
    - {name: driver_lane_change/ppo, config: ../driver_lane_change_ppo.yaml,
       labels: {task: driver_lane_change, method: ppo}}
    - {name: driver_lane_change/ppo_lag, config: ../driver_lane_change_ppo_lag.yaml,
       labels: {task: driver_lane_change, method: ppo_lag}}
    - {name: driver_lane_change/rlsf, config: ../driver_lane_change_rlsf.yaml,
       labels: {task: driver_lane_change, method: rlsf}}
    - {name: driver_lane_change/random, config: ../driver_lane_change_ppo_lag.yaml,
       set: ['algorithm=random', 'run.iterations=10'],
       labels: {task: driver_lane_change, method: random}}
    - {name: point_circle/rlsf_lidar, config: ../point_circle_rlsf.yaml,
       set: ['cost_model.feature_parts=[magnetometer, circle_lidar]'],
       labels: {task: point_circle, method: rlsf_lidar}}
    - {name: car_circle/transfer, config: ../car_circle_rlsf.yaml,
       set: ['cost_model.load={run:point_circle/rlsf_lidar}', 'cost_model.feature_parts=[magnetometer, circle_lidar]'],
       labels: {task: car_circle, method: transfer}}
    - {name: point_goal/rlsf_lidar, config: ../point_goal_rlsf.yaml,
       set: ['cost_model.feature_parts=[hazards_lidar]'],
       labels: {task: point_goal, method: rlsf_lidar}}
    - {name: car_goal/transfer, config: ../car_goal_rlsf.yaml,
       set: ['cost_model.load={run:point_goal/rlsf_lidar}', 'cost_model.feature_parts=[hazards_lidar]'],
       labels: {task: car_goal, method: transfer}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper
