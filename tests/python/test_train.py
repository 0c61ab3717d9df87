"""Training from Python: the C++ loop of `rlsf train`, its metrics the CLI's to the bit, progress,
stopping, read_run and the errors."""

import csv
import subprocess
import sys

import numpy as np
import pytest

import rlsf

SHORT = {"run.iterations": 3, "env.num_envs": 2, "env.steps_per_env": 250, "threads": 1,
         "run.checkpoint_every_iterations": 0}


def metrics_without_wall_time(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    keep = [i for i, name in enumerate(rows[0]) if name != "wall_seconds"]
    return [[row[i] for i in keep] for row in rows]


def test_rlsf_run_from_python_equals_the_cli_run(tmp_path, source_dir, rlsf_binary):
    config = source_dir / "configs" / "point_circle_rlsf.yaml"
    seen = []
    result = rlsf.train(config, overrides=SHORT, out=tmp_path / "py", progress=seen.append)
    assert result["completed"] and not result["stopped"] and result["iterations"] == 3
    assert [row["iteration"] for row in seen] == [1, 2, 3]
    assert result["env_steps"] == 3 * 2 * 250
    sets = [arg for key, value in SHORT.items() for arg in ("--set", f"{key}={value}")]
    subprocess.run([str(rlsf_binary), "train", "--config", str(config), *sets, "--out",
                    str(tmp_path / "cli")], check=True, capture_output=True)
    assert (metrics_without_wall_time(tmp_path / "py" / "metrics.csv")
            == metrics_without_wall_time(tmp_path / "cli" / "metrics.csv"))
    metrics = rlsf.read_run(tmp_path / "py")
    assert metrics["iteration"].dtype == np.float64
    assert np.array_equal(metrics["iteration"], [1, 2, 3])
    assert np.array_equal(metrics["episode_return"], [row["episode_return"] for row in seen],
                          equal_nan=True)
    assert metrics["summary"]["env_steps"] == 1500


def test_a_config_as_a_dict_and_a_stop_from_the_callback(tmp_path):
    config = {"algorithm": "ppo_lagrangian", "env": {"name": "pendulum_constrained",
                                                     "num_envs": 2, "steps_per_env": 200},
              "threads": 1, "run": {"iterations": 10, "checkpoint_every_iterations": 0}}
    result = rlsf.train(config, out=tmp_path / "run", progress=lambda row: row["iteration"] < 2)
    assert result["stopped"] and not result["completed"] and result["iterations"] == 2
    assert len(rlsf.read_run(tmp_path / "run")["iteration"]) == 2


def test_an_exception_in_the_callback_reaches_the_caller(tmp_path):
    def fail(row):
        raise KeyError("from the callback")
    with pytest.raises(KeyError, match="from the callback"):
        rlsf.train({"algorithm": "ppo", "env": {"name": "pendulum", "num_envs": 1,
                                                "steps_per_env": 200}, "threads": 1},
                   overrides={"run.iterations": 5}, out=tmp_path / "run", progress=fail)
    assert len(rlsf.read_run(tmp_path / "run")["iteration"]) == 1


def test_training_errors(tmp_path, source_dir):
    with pytest.raises(FileNotFoundError):
        rlsf.train(tmp_path / "missing.yaml", out=tmp_path / "a")
    with pytest.raises(ValueError, match="env.num_envz"):
        rlsf.train(source_dir / "configs" / "point_circle_rlsf.yaml",
                   overrides={"env.num_envz": 2}, out=tmp_path / "b")
    assert not (tmp_path / "b").exists()  # a bad option leaves no folder behind
    with pytest.raises(ValueError, match="algorithm"):
        rlsf.train({"algorithm": "ppo_lagrange"}, out=tmp_path / "c")
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "metrics.csv").write_text("x\n")
    with pytest.raises(ValueError, match="out"):
        rlsf.train({"algorithm": "ppo", "env": {"name": "pendulum"}}, out=tmp_path / "d")
    with pytest.raises(ValueError, match="out"):
        rlsf.train({"algorithm": "ppo"})
    with pytest.raises(FileNotFoundError):
        rlsf.read_run(tmp_path / "nothing")


def test_ctrl_c_stops_with_a_checkpoint_then_raises(tmp_path):
    import signal

    def interrupt(row):
        if row["iteration"] == 2:
            signal.raise_signal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        rlsf.train({"algorithm": "ppo", "env": {"name": "pendulum", "num_envs": 1,
                                                "steps_per_env": 200}, "threads": 1},
                   overrides={"run.iterations": 50}, out=tmp_path / "run", progress=interrupt)
    run = rlsf.read_run(tmp_path / "run")
    assert len(run["iteration"]) == 2
    assert run["summary"]["iterations"] == 2 and run["summary"]["finished"] is False
    assert [p.name for p in (tmp_path / "run" / "checkpoints").iterdir()] == [
        "iteration_00000002.ckpt"]


def test_read_run_gives_a_dataframe_when_pandas_imports(tmp_path, monkeypatch):
    import types
    made = {}

    class FakeFrame(dict):
        def __init__(self, columns):
            super().__init__(columns)
            self.attrs = {}
            made["frame"] = self

    pandas = types.ModuleType("pandas")
    pandas.DataFrame = FakeFrame
    monkeypatch.setitem(sys.modules, "pandas", pandas)
    rlsf.train({"algorithm": "ppo", "env": {"name": "pendulum", "num_envs": 1,
                                            "steps_per_env": 200}, "threads": 1},
               overrides={"run.iterations": 2}, out=tmp_path / "run")
    frame = rlsf.read_run(tmp_path / "run")
    assert frame is made["frame"] and np.array_equal(frame["iteration"], [1, 2])
    assert frame.attrs["summary"]["iterations"] == 2 and "summary" not in frame
