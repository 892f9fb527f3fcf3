"""Gymnasium's recorded rollouts (tests/data/gymnasium, tests/data/README.md) replayed through
erts.make: every observation, reward and flag equal, float32 observations bit for bit and the
float64 rewards exactly, as the C++ replay tests (tests/envs, tests/box2d) check them."""

import numpy as np
import pytest

import erts
from conftest import load_jsonl

FILES = [
    "CartPole-v1.jsonl", "CartPole-v1.scripted.jsonl",
    "Pendulum-v1.jsonl",
    "MountainCar-v0.jsonl", "MountainCar-v0.scripted.jsonl",
    "MountainCarContinuous-v0.jsonl", "MountainCarContinuous-v0.scripted.jsonl",
    "Acrobot-v1.jsonl", "Acrobot-v1.scripted.jsonl",
    "LunarLander-v3.jsonl", "LunarLanderContinuous-v3.jsonl",
    "BipedalWalker-v3.jsonl", "BipedalWalkerHardcore-v3.jsonl",
]


def as_f32(values) -> np.ndarray:
    # The recordings hold float32 values written as float64: exact in float32.
    return np.asarray(values, dtype=np.float64).astype(np.float32)


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype == np.float32 and a.shape == b.shape and \
        np.array_equal(a.view(np.uint32), b.view(np.uint32))


@pytest.mark.parametrize("name", FILES)
def test_replay_bit_for_bit(name):
    rollouts = load_jsonl(name)
    steps = 0
    for rec in rollouts:
        env = erts.make(rec["env"])
        obs, info = env.reset(seed=rec["seed"])
        assert info == {}
        assert same_bits(obs, as_f32(rec["reset_obs"])), f"seed {rec['seed']}: reset obs"
        discrete = isinstance(env.action_space, erts.spaces.Discrete)
        for t, action in enumerate(rec["actions"]):
            a = int(action) if discrete else np.asarray(action, dtype=np.float32)
            obs, reward, terminated, truncated, info = env.step(a)
            where = f"{rec['env']} seed {rec['seed']} step {t}"
            assert same_bits(obs, as_f32(rec["obs"][t])), where + ": obs"
            assert type(reward) is float and reward == rec["rewards"][t], where + ": reward"
            assert terminated is rec["terminated"][t], where + ": terminated"
            assert truncated is rec["truncated"][t], where + ": truncated"
            steps += 1
        env.close()
    assert steps > 0


def test_box_action_as_float64_list_is_rounded_like_float32():
    # A Box action reaches the env as float32 (Gymnasium's dtype): a list of float64 values
    # steps exactly as their float32 array does.
    rec = load_jsonl("Pendulum-v1.jsonl")[0]
    a, b = erts.make("Pendulum-v1"), erts.make("Pendulum-v1")
    a.reset(seed=rec["seed"])
    b.reset(seed=rec["seed"])
    for action in rec["actions"][:50]:
        ra = a.step([float(v) for v in action])
        rb = b.step(np.asarray(action, dtype=np.float32))
        assert same_bits(ra[0], rb[0]) and ra[1] == rb[1]
