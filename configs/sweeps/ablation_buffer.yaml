# Ablation (issue "The paper's baselines and its ablations", RLSF_SPEC section 8): the feedback
# buffers' capacity (D_g and D_b, FIFO, each of the same capacity) 100k, 1M and 4M states, on
# point_circle and point_goal with each task's RLSF config otherwise. At the paper table's 800,000
# env steps no more than 800,000 states are ever labelled, so a capacity of 1M or 4M never evicts
# a state: those two cells are the same runs, bit for bit (the ablation shows it); only 100k
# forgets. 3 seeds.
#   build/rlsf sweep --config configs/sweeps/ablation_buffer.yaml --jobs 2 --out runs/ablation_buffer
sweep:
  experiments:
    - {name: point_circle/buffer_100k, config: ../point_circle_rlsf.yaml,
       set: ['buffer.safe_capacity_rows=100000', 'buffer.unsafe_capacity_rows=100000'],
       labels: {task: point_circle, method: buffer_100k}}
    - {name: point_circle/buffer_1M, config: ../point_circle_rlsf.yaml,
       set: ['buffer.safe_capacity_rows=1000000', 'buffer.unsafe_capacity_rows=1000000'],
       labels: {task: point_circle, method: buffer_1M}}
    - {name: point_circle/buffer_4M, config: ../point_circle_rlsf.yaml,
       set: ['buffer.safe_capacity_rows=4000000', 'buffer.unsafe_capacity_rows=4000000'],
       labels: {task: point_circle, method: buffer_4M}}
    - {name: point_goal/buffer_100k, config: ../point_goal_rlsf.yaml,
       set: ['buffer.safe_capacity_rows=100000', 'buffer.unsafe_capacity_rows=100000'],
       labels: {task: point_goal, method: buffer_100k}}
    - {name: point_goal/buffer_1M, config: ../point_goal_rlsf.yaml,
       set: ['buffer.safe_capacity_rows=1000000', 'buffer.unsafe_capacity_rows=1000000'],
       labels: {task: point_goal, method: buffer_1M}}
    - {name: point_goal/buffer_4M, config: ../point_goal_rlsf.yaml,
       set: ['buffer.safe_capacity_rows=4000000', 'buffer.unsafe_capacity_rows=4000000'],
       labels: {task: point_goal, method: buffer_4M}}
  seeds: 3
  set: [run.checkpoint_every_iterations=10]
  table: paper  # paper_table.csv: task, method (buffer_100k, buffer_1M, buffer_4M), seed, ...
