import sys

import matplotlib
import matplotlib.pyplot as plt
import rlsf

matplotlib.use("Agg")
out = sys.argv[1] if len(sys.argv) > 1 else "runs/python_example"
iterations = int(sys.argv[2]) if len(sys.argv) > 2 else 100
rlsf.train("configs/point_circle_rlsf.yaml", overrides={"run.iterations": iterations}, out=out,
           progress=lambda row: print(f"iteration {row['iteration']:.0f}: "
                                      f"return {row['episode_return']:.1f}"))
run = rlsf.read_run(out)
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.5))
left.plot(run["env_steps"], run["episode_return"])
left.set(xlabel="env steps", ylabel="episode return")
right.plot(run["env_steps"], run["episode_cost"])
right.set(xlabel="env steps", ylabel="episode cost (true)")
fig.tight_layout()
fig.savefig(f"{out}/return_and_cost.png")
