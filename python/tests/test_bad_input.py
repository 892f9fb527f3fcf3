"""Bad input raises a Python exception carrying the C++ message; the interpreter goes on."""

import numpy as np
import pytest

import erts


def test_unknown_env_id():
    with pytest.raises(ValueError, match=r"unknown env id 'CartPole-v0' \(did you mean 'CartPole-v1'\?\); known ids:"):
        erts.make("CartPole-v0")
    with pytest.raises(ValueError, match="unknown env id"):
        erts.vector.make("NoSuchEnv-v9", 2)


def test_bad_parameters():
    with pytest.raises(ValueError, match=r"keyword hardcore: unknown key 'hardcore' for env BipedalWalker-v3"):
        erts.make("BipedalWalker-v3", hardcore=True)
    with pytest.raises(ValueError, match=r"keyword max_episode_steps: env CartPole-v1\.max_episode_steps"):
        erts.make("CartPole-v1", max_episode_steps="many")
    with pytest.raises(ValueError, match="max_episode_steps"):
        erts.make("CartPole-v1", max_episode_steps=-3)
    with pytest.raises(ValueError, match="max_episode_steps"):
        erts.make("CartPole-v1", max_episode_steps=2.5)
    with pytest.raises(ValueError, match="gravity"):
        erts.make("LunarLander-v3", gravity=-20.0)
    with pytest.raises(ValueError, match="render"):
        erts.make("CarRacing-v3", render="pretty")
    with pytest.raises(ValueError, match="a parameter must be a bool, int, float or str, got list"):
        erts.make("CartPole-v1", max_episode_steps=[1])
    with pytest.raises(ValueError, match="autoreset_mode"):
        erts.vector.make("CartPole-v1", 2, autoreset_mode="sometimes")
    with pytest.raises(ValueError, match="num_envs must be at least 1"):
        erts.vector.make("CartPole-v1", 0)


def test_bad_actions():
    env = erts.make("Pendulum-v1")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action\[0\] = nan is not a finite float32"):
        env.step(np.array([np.nan], np.float32))
    with pytest.raises(ValueError, match=r"is not a finite float32"):
        env.step([1e39])
    with pytest.raises(ValueError, match=r"action has shape \(10000000,\), expected \(1,\)"):
        env.step(np.zeros(10_000_000))
    with pytest.raises(ValueError, match=r"action has shape \(\), expected \(1,\)"):
        env.step(0.5)
    cart = erts.make("CartPole-v1")
    cart.reset(seed=0)
    with pytest.raises(ValueError, match=r"out of range for Discrete\(2\)"):
        cart.step(10 ** 30)
    with pytest.raises(TypeError, match=r"must be an integer"):
        cart.step(float("nan"))


def test_bad_seeds():
    env = erts.make("CartPole-v1")
    with pytest.raises(ValueError, match="non-negative"):
        env.reset(seed=-1)
    with pytest.raises(ValueError, match="below 2\\*\\*64"):
        env.reset(seed=2 ** 64)
    with pytest.raises(TypeError, match="seed must be"):
        env.reset(seed=1.5)
    with pytest.raises(ValueError, match="options"):
        env.reset(seed=0, options={"low": -0.1})


def test_wrong_state():
    env = erts.make("CartPole-v1")
    with pytest.raises(RuntimeError, match="CartPole-v1: step before the first reset"):
        env.step(0)
    env.reset(seed=0)
    while not any(env.step(1)[2:4]):
        pass
    with pytest.raises(RuntimeError, match="the episode has ended"):
        env.step(1)
    env.close()
    for call in (lambda: env.step(0), lambda: env.reset(seed=0), lambda: env.render()):
        with pytest.raises(RuntimeError, match="CartPole-v1: the env is closed"):
            call()
    venv = erts.vector.make("CartPole-v1", 2)
    with pytest.raises(RuntimeError, match="step before the first reset"):
        venv.step(np.zeros(2, np.int64))
    venv.close()
    with pytest.raises(RuntimeError, match="the env is closed"):
        venv.reset(seed=0)


def test_bad_study_folder(tmp_path):
    with pytest.raises(ValueError, match=str(tmp_path)):
        erts.load(tmp_path)
