"""Tasks from Python: Gymnasium's API, bit-for-bit equality with the C++ rollout, zero copy,
errors."""

import sys
import types

import numpy as np
import pytest

import rlsf
from rlsf import _rlsf


def random_actions(spec, shape, seed):
    rng = np.random.default_rng(seed)
    low, high = np.asarray(spec["action_low"]), np.asarray(spec["action_high"])
    # A little beyond the bounds too: the clipping must be the C++ one.
    return rng.uniform(low - 0.2, high + 0.2, size=shape + (spec["action_dim"],))


@pytest.mark.parametrize("task", rlsf.tasks())
def test_env_rollout_equals_cpp_rollout(task):
    spec = rlsf.task_spec(task)
    steps = min(spec["horizon"] + 20, 1100)
    actions = random_actions(spec, (steps, 1), seed=3)
    ref = _rlsf._reference_rollout(task, 11, 1, actions)
    env = rlsf.make(task, seed=11)
    obs, _ = env.reset()
    assert obs.dtype == np.float64 and obs.shape == env.observation_space.shape
    assert np.array_equal(obs, ref["first_observations"][0])
    ended = 0
    for t in range(steps):
        obs, reward, terminated, truncated, info = env.step(actions[t, 0])
        assert np.array_equal(obs, ref["step_observations"][t, 0]), f"{task} step {t}"
        assert reward == ref["rewards"][t, 0] and info["cost"] == ref["costs"][t, 0]
        assert terminated == ref["terminated"][t, 0] and truncated == ref["truncated"][t, 0]
        if terminated or truncated:
            ended += 1
            obs, _ = env.reset()
            assert np.array_equal(obs, ref["observations"][t, 0]), f"{task} reset after {t}"
    if spec["horizon"] + 20 <= 1100:
        assert ended >= 1, f"{task}: no episode ended in {steps} steps (horizon {spec['horizon']})"


@pytest.mark.parametrize("task", rlsf.tasks())
def test_vector_env_equals_cpp_rollout(task):
    spec = rlsf.task_spec(task)
    steps = 120
    actions = random_actions(spec, (steps, 3), seed=5)
    ref = _rlsf._reference_rollout(task, 21, 3, actions)
    venv = rlsf.VectorEnv(task, 3, threads=2, seed=21)
    obs, _ = venv.reset()
    assert np.array_equal(obs, ref["first_observations"])
    for t in range(steps):
        obs, rewards, terminated, truncated, info = venv.step(np.ascontiguousarray(actions[t]))
        assert np.array_equal(obs, ref["observations"][t]), f"{task} step {t}"
        assert np.array_equal(rewards, ref["rewards"][t])
        assert np.array_equal(info["cost"], ref["costs"][t])
        assert np.array_equal(terminated, ref["terminated"][t])
        assert np.array_equal(truncated, ref["truncated"][t])
        ended = terminated | truncated
        assert np.array_equal(info["final_observation"][ended], ref["step_observations"][t][ended])


def test_vector_env_arrays_view_the_cpp_buffers():
    venv = rlsf.VectorEnv("point_circle", 8, threads=2, seed=1)
    obs, _ = venv.reset()
    assert obs.shape == (8, venv.spec["obs_dim"])
    assert obs.__array_interface__["data"][0] == venv._buffer_address("observations")
    before = obs.copy()
    result = venv.step(np.ones((8, 2)))
    o, rewards, _, _, info = result
    assert o is obs  # the same array, now holding the next observations: no copy was made
    assert not np.array_equal(o, before)
    assert rewards.__array_interface__["data"][0] == venv._buffer_address("rewards")
    assert info["cost"].__array_interface__["data"][0] == venv._buffer_address("costs")
    assert not obs.flags.writeable and not rewards.flags.writeable
    with pytest.raises(ValueError):
        obs[0, 0] = 1.0
    # The views keep the buffers alive after the VectorEnv is gone.
    del venv, result
    assert np.isfinite(obs).all()


def test_vector_env_episode_statistics():
    venv = rlsf.VectorEnv("pendulum", 4, threads=1, seed=2)
    venv.reset()
    spec = venv.spec
    returns = np.zeros(4)
    for _ in range(spec["horizon"]):
        _, rewards, _, _, _ = venv.step(np.full((4, 1), 0.5))
        returns += rewards
    episodes = venv.finished_episodes()
    assert len(episodes) == 4 and venv.finished_episodes() == []
    for e in episodes:
        assert e["length"] == spec["horizon"]
        assert e["return"] == pytest.approx(returns[e["slot"]], rel=1e-12)


def test_spaces_without_gymnasium():
    env = rlsf.make("pendulum", seed=0)
    spec = env.spec
    assert env.action_space.shape == (spec["action_dim"],)
    assert env.action_space.dtype == np.float64
    assert np.array_equal(env.action_space.low, spec["action_low"])
    assert np.array_equal(env.action_space.high, spec["action_high"])
    assert env.observation_space.shape == (spec["obs_dim"],)
    for _ in range(20):
        assert env.action_space.contains(env.action_space.sample())
    venv = rlsf.VectorEnv("pendulum", 5)
    assert venv.action_space.shape == (5, spec["action_dim"])
    assert venv.single_action_space.shape == (spec["action_dim"],)


def test_spaces_are_gymnasiums_when_it_imports(monkeypatch):
    made = []

    class FakeBox:
        def __init__(self, low, high, shape, dtype):
            made.append((np.asarray(low).copy(), np.asarray(high).copy(), shape, dtype))
            self.shape = shape

    gymnasium = types.ModuleType("gymnasium")
    gymnasium.spaces = types.SimpleNamespace(Box=FakeBox)
    monkeypatch.setitem(sys.modules, "gymnasium", gymnasium)
    env = rlsf.make("point_circle")
    assert isinstance(env.action_space, FakeBox) and isinstance(env.observation_space, FakeBox)
    low, high, shape, dtype = made[1]
    assert shape == (2,) and dtype == np.float64 and np.array_equal(low, [-1, -1])


def test_action_errors_name_what_came_and_what_was_expected():
    env = rlsf.make("point_circle", seed=1)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2))
    env.reset()
    with pytest.raises(ValueError, match=r"action: got 'float32 of shape \(2,\)', expected float64"):
        env.step(np.zeros(2, dtype=np.float32))
    with pytest.raises(ValueError, match=r"got 'float64 of shape \(3,\)', expected float64 of shape \(2,\)"):
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0.0]))
    env.step([0, 1])  # a list of integers is read exactly as float64
    env.step(np.zeros((2, 2))[:, 0])  # a strided view: copied, the values unchanged
    venv = rlsf.VectorEnv("point_circle", 4)
    venv.reset()
    with pytest.raises(ValueError, match=r"actions: got 'float64 of shape \(4, 3\)', expected float64 of shape \(4, 2\)"):
        venv.step(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="int64"):
        venv.step(np.zeros((4, 2), dtype=np.int64))


def test_bad_names_and_sizes():
    with pytest.raises(ValueError, match="point_circle"):
        rlsf.make("point_circel")
    with pytest.raises(ValueError, match="num_envs"):
        rlsf.VectorEnv("pendulum", 0)
    with pytest.raises(ValueError, match="threads"):
        rlsf.VectorEnv("pendulum", 2, threads=0)


def test_reset_seeds_restart_the_episode_stream():
    env = rlsf.make("point_goal", seed=4)
    first, _ = env.reset()
    second, _ = env.reset()
    assert not np.array_equal(first, second)
    again, _ = env.reset(seed=4)
    assert np.array_equal(first, again)
