algorithm: rlsf
env: {name: pendulum_constrained, num_envs: 2}
--set
run.iterations=3
policy.hidden_sizes=[8, 8]
feedback.segment_length=10
