"""RLSF from Python: the library's tasks, cost learning and training loop at C++ speed.

    import rlsf
    env = rlsf.make("point_circle", seed=1)
    obs, info = env.reset()
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    info["cost"]                                # the true cost of the step

    venv = rlsf.VectorEnv("point_circle", num_envs=8, threads=2, seed=1)
    obs, info = venv.reset()                    # (8, obs_dim), a view of the C++ buffer
    obs, rewards, terminated, truncated, info = venv.step(actions)   # actions (8, action_dim)

    result = rlsf.train("configs/point_circle_rlsf.yaml", overrides={"run.iterations": 20},
                        out="runs/from_python")
    metrics = rlsf.read_run("runs/from_python")  # numpy arrays (a DataFrame with pandas)

Arrays are checked, never cast: actions are float64, features float32 (the classifier computes in
float); a wrong dtype or shape raises ValueError. A VectorEnv's arrays are read-only views that the
next step overwrites: copy what you keep. Errors of the C++ core arrive with their message: ValueError
for a bad value, FileNotFoundError for a missing file, RuntimeError otherwise.
"""

import csv
import errno
import json
import math
import os

import numpy as np

from . import _rlsf
from ._rlsf import CostModel, FeedbackSet, algorithms, fit_cost, selectors, solvers, task_spec, tasks

__version__ = _rlsf.__version__

__all__ = ["Box", "CostModel", "Env", "FeedbackSet", "VectorEnv", "algorithms", "fit_cost",
           "load_cost_model", "make", "read_feedback", "read_run", "selectors", "solvers",
           "task_spec", "tasks", "train"]


class Box:
    """A box of R^n as Gymnasium's spaces.Box has it (used when gymnasium is not installed)."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low)
        self.shape = tuple(shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and bool(np.all(x >= self.low))
                and bool(np.all(x <= self.high)))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def _box(low, high, shape):
    """gymnasium.spaces.Box when gymnasium imports, else our Box."""
    try:
        from gymnasium import spaces
    except ImportError:
        return Box(low, high, shape, np.float64)
    return spaces.Box(low=np.asarray(low, dtype=np.float64), high=np.asarray(high, dtype=np.float64),
                      shape=shape, dtype=np.float64)


def _spaces(spec):
    obs = _box(np.full(spec["obs_dim"], -np.inf), np.full(spec["obs_dim"], np.inf),
               (spec["obs_dim"],))
    act = _box(np.asarray(spec["action_low"]), np.asarray(spec["action_high"]),
               (spec["action_dim"],))
    return obs, act


class Env(_rlsf._Env):
    """One task with Gymnasium's API: reset(seed=None) -> (obs, info); step(action) -> (obs,
    reward, terminated, truncated, info) with the true cost in info["cost"]."""

    def __init__(self, task, seed=0):
        super().__init__(task, seed)
        self.observation_space, self.action_space = _spaces(self.spec)
        self.metadata = {"render_modes": []}
        self.render_mode = None

    @property
    def unwrapped(self):
        return self

    def close(self):
        pass


class VectorEnv(_rlsf._VectorEnv):
    """num_envs episodes of one task stepped together on `threads` threads (the GIL released),
    with auto-reset: where an episode ended, obs holds the next episode's first observation and
    info["final_observation"] the ended one's last. The arrays view the C++ buffers (no copy)."""

    def __init__(self, task, num_envs, threads=1, seed=0):
        super().__init__(task, num_envs, threads, seed)
        self.single_observation_space, self.single_action_space = _spaces(self.spec)
        n = num_envs
        low = np.broadcast_to(self.single_action_space.low, (n,) + self.single_action_space.shape)
        high = np.broadcast_to(self.single_action_space.high, low.shape)
        self.action_space = _box(low, high, low.shape)
        obs_shape = (n,) + self.single_observation_space.shape
        self.observation_space = _box(np.full(obs_shape, -np.inf), np.full(obs_shape, np.inf),
                                      obs_shape)

    def close(self):
        pass


def make(task, seed=0):
    """The task `task` (one of rlsf.tasks()) as an Env whose episodes come from `seed`."""
    return Env(task, seed)


def _missing(path, what):
    return FileNotFoundError(errno.ENOENT, f"{what}: no such file or folder", path)


def load_cost_model(path):
    """A cost model written by CostModel.save or `rlsf fit-cost`."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise _missing(path, "cost model")
    return _rlsf.load_cost_model(path)


def read_feedback(path):
    """A feedback CSV of `rlsf collect` (or FeedbackSet.write_csv) as a FeedbackSet."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise _missing(path, "feedback")
    return FeedbackSet.read_csv(path)


def _yaml_value(value):
    """A value as a YAML scalar or flow list, for a `key=value` override."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else (".nan" if math.isnan(value) else
                                                         (".inf" if value > 0 else "-.inf"))
    return str(value)


def _flatten(prefix, mapping, out):
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            _flatten(name + ".", value, out)
        else:
            out.append(f"{name}={_yaml_value(value)}")
    return out


def train(config, overrides=None, out=None, progress=None):
    """Runs the C++ training loop of `rlsf train` in the new folder `out`.

    config: a YAML file (as `rlsf train --config`) or a dict of the same keys (nested or dotted).
    overrides: {key: value}, applied after the config (as `--set key=value`).
    progress: called with each iteration's metrics (a dict); returning False stops the run.
    Ctrl-C stops it after the iteration in progress, with a checkpoint, and raises
    KeyboardInterrupt. Returns the summary (summary.json's keys) with "completed", "stopped",
    "iterations" and "out".
    """
    if out is None:
        raise ValueError("out: got None, expected the run's folder (a new or empty one)")
    assignments = []
    config_path = ""
    if isinstance(config, dict):
        _flatten("", config, assignments)
    else:
        config_path = os.fspath(config)
        if not os.path.isfile(config_path):
            raise _missing(config_path, "config")
    if overrides:
        _flatten("", dict(overrides), assignments)
    if progress is not None and not any(a.startswith("run.progress=") for a in assignments):
        assignments.append("run.progress=off")  # the callback shows it
    result = _rlsf._train(config_path, assignments, os.fspath(out), progress)
    summary = json.loads(result.pop("summary_json"))
    summary.update(result)
    summary["out"] = os.fspath(out)
    return summary


def read_run(run):
    """A run folder's metrics.csv as {column: float64 array} (a pandas DataFrame when pandas
    imports), with the run's summary.json, when it has one, in .attrs / ["summary"]."""
    run = os.fspath(run)
    path = os.path.join(run, "metrics.csv")
    if not os.path.isfile(path):
        raise _missing(path, "metrics of the run")
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError(f"{path}: got an empty file, expected a header and a row per iteration")
    header, body = rows[0], rows[1:]
    for number, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError(f"{path}:{number}: got {len(row)} cells, expected {len(header)}")
    columns = {name: np.array([float(row[i]) for row in body], dtype=np.float64)
               for i, name in enumerate(header)}
    summary = None
    summary_path = os.path.join(run, "summary.json")
    if os.path.isfile(summary_path):
        with open(summary_path) as f:
            summary = json.load(f)
    try:
        import pandas
    except ImportError:
        if summary is not None:
            columns["summary"] = summary
        return columns
    frame = pandas.DataFrame(columns)
    frame.attrs["summary"] = summary
    return frame
