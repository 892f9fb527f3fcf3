"""erts.vector.make equals N single envs stepped by hand with the same actions, autoreset
included, in Gymnasium 1.x's next-step and same-step modes."""

import numpy as np
import pytest

import erts

# (env id, parameters, steps): short episodes (CartPole's random-action falls, a 30-step
# Pendulum TimeLimit, LunarLander's crashes) so that every env autoresets several times.
CASES = [
    ("CartPole-v1", {}, 200),
    ("Pendulum-v1", {"max_episode_steps": 30}, 100),
    ("LunarLander-v3", {}, 250),
    ("LunarLanderContinuous-v3", {"max_episode_steps": 40}, 100),
    # the walkers step together (their physics in lockstep and vector lanes): each env's bits
    ("BipedalWalker-v3", {"max_episode_steps": 40}, 100),
    ("BipedalWalkerHardcore-v3", {"max_episode_steps": 40}, 100),
    # pixels: uint8 observations, final_obs included (episodes of 12 steps end in both modes)
    ("CarRacing-v3", {"max_episode_steps": 12, "render": "fast"}, 30),
]


def by_hand(env_id, params, n, seed, actions, mode):
    """What the vector env must return, from n single envs."""
    envs = [erts.make(env_id, **params) for _ in range(n)]
    obs = np.stack([e.reset(seed=seed + i)[0] for i, e in enumerate(envs)])
    pending = [False] * n
    out = []
    for a in actions:
        o = np.empty_like(obs)
        rew = np.zeros(n)
        term = np.zeros(n, bool)
        trunc = np.zeros(n, bool)
        final = {}
        for i, e in enumerate(envs):
            if mode == "next_step" and pending[i]:
                o[i] = e.reset()[0]
                pending[i] = False
                continue
            o[i], rew[i], term[i], trunc[i], _ = e.step(a[i])
            if term[i] or trunc[i]:
                if mode == "next_step":
                    pending[i] = True
                else:
                    final[i] = o[i].copy()
                    o[i] = e.reset()[0]
        out.append((o, rew, term, trunc, final))
    return obs, out


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
@pytest.mark.parametrize("env_id,params,steps", CASES)
def test_vector_equals_single_envs(env_id, params, steps, mode):
    n, seed = 4, 100
    venv = erts.vector.make(env_id, n, autoreset_mode=mode, **params)
    assert venv.num_envs == n
    assert venv.single_observation_space == erts.make(env_id).observation_space
    assert venv.observation_space.shape == (n,) + venv.single_observation_space.shape
    assert venv.action_space.shape == (n,) + venv.single_action_space.shape
    venv.action_space.seed(9)
    actions = [venv.action_space.sample() for _ in range(steps)]
    obs0, expected = by_hand(env_id, params, n, seed, actions, mode)

    obs, info = venv.reset(seed=seed)
    assert info == {} and obs.dtype == venv.single_observation_space.dtype and np.array_equal(obs, obs0)
    ends = 0
    for t, a in enumerate(actions):
        obs, rew, term, trunc, info = venv.step(a)
        e_obs, e_rew, e_term, e_trunc, e_final = expected[t]
        assert obs.dtype == venv.single_observation_space.dtype and rew.dtype == np.float64
        assert term.dtype == trunc.dtype == np.bool_
        assert np.array_equal(obs, e_obs), f"step {t}"
        assert np.array_equal(rew, e_rew) and np.array_equal(term, e_term) and np.array_equal(trunc, e_trunc)
        if mode == "same_step" and e_final:
            mask = info["_final_obs"]
            assert sorted(np.flatnonzero(mask)) == sorted(e_final)
            for i, fo in e_final.items():
                assert np.array_equal(info["final_obs"][i], fo)
        elif mode == "same_step":
            assert "final_obs" not in info
        ends += int(np.sum(term | trunc))
    assert ends >= n, "the case must end episodes so that autoreset is exercised"


def test_arrays_are_preallocated():
    venv = erts.vector.make("CartPole-v1", 3)
    obs0, _ = venv.reset(seed=0)
    first = venv.step(np.zeros(3, np.int64))
    second = venv.step(np.ones(3, np.int64))
    for a, b in zip(first[:4], second[:4]):
        assert a is b
    assert second[0] is obs0


def test_seed_list_and_unseeded_reset():
    venv = erts.vector.make("MountainCar-v0", 3)
    obs, _ = venv.reset(seed=[5, None, 7])
    assert np.array_equal(obs[0], erts.make("MountainCar-v0").reset(seed=5)[0])
    assert np.array_equal(obs[2], erts.make("MountainCar-v0").reset(seed=7)[0])
    with pytest.raises(ValueError, match="3 envs"):
        venv.reset(seed=[1, 2])


def test_vector_rejects_bad_actions_without_stepping():
    venv = erts.vector.make("CartPole-v1", 2)
    venv.reset(seed=0)
    for bad, error in [(np.array([0, 2]), ValueError), (np.array([0]), ValueError),
                       (np.array([0.0, 1.0]), TypeError), (np.array([-1, 0]), ValueError),
                       ([[0, 1]], ValueError), (np.array(["a", "b"]), TypeError)]:
        with pytest.raises(error):
            venv.step(bad)
    # Nothing was stepped: the next valid step is a fresh vector env's first.
    fresh = erts.vector.make("CartPole-v1", 2)
    fresh.reset(seed=0)
    assert np.array_equal(venv.step(np.array([0, 1]))[0], fresh.step(np.array([0, 1]))[0])

    w = erts.vector.make("BipedalWalker-v3", 2)
    w.reset(seed=0)
    for bad, error in [(np.zeros((2, 3)), ValueError), (np.zeros(4), ValueError),
                       (np.full((2, 4), np.nan), ValueError), (np.zeros((2, 4), complex), TypeError)]:
        with pytest.raises(error):
            w.step(bad)
    fresh = erts.vector.make("BipedalWalker-v3", 2)
    fresh.reset(seed=0)
    a = np.full((2, 4), 0.5, np.float32)
    assert np.array_equal(w.step(a)[0], fresh.step(a)[0])
