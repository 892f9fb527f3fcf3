"""Gymnasium 1.x API conformance, in the spirit of gymnasium.utils.env_checker.check_env, for
every env id of the C++ registry."""

import inspect

import numpy as np
import pytest

import erts
from erts import spaces

IDS = erts.env_ids()


def test_registry_ids_reach_python():
    assert "CartPole-v1" in IDS and "BipedalWalker-v3" in IDS and "CarRacing-v3" in IDS
    assert len(IDS) == len(set(IDS)) >= 10


def check_space(space):
    if isinstance(space, spaces.Discrete):
        assert int(space.n) >= 1
        assert space.shape == ()
        for _ in range(20):
            x = space.sample()
            assert isinstance(x, np.integer) and space.contains(x)
        assert space.contains(0) and space.contains(int(space.n) - 1)
        assert not space.contains(int(space.n)) and not space.contains(-1) and not space.contains(0.5)
    else:
        assert isinstance(space, spaces.Box)
        # Gymnasium's dtypes: uint8 for an image observation (Box(0, 255, (H, W, C))), else float32
        pixels = len(space.shape) == 3 and np.all(space.low == 0) and np.all(space.high == 255)
        assert space.dtype == (np.uint8 if pixels else np.float32)
        assert space.low.dtype == space.high.dtype == space.dtype
        assert space.low.shape == space.high.shape == space.shape
        assert np.all(space.low <= space.high)
        x = space.sample()
        assert x.dtype == space.dtype and x.shape == space.shape and space.contains(x)
        assert not space.contains(np.zeros((1,) + space.shape, dtype=space.dtype))
    assert space.seed(3) == [3]
    a = space.sample()
    space.seed(3)
    assert np.array_equal(space.sample(), a)


@pytest.mark.parametrize("env_id", IDS)
def test_api(env_id):
    env = erts.make(env_id)
    assert env.spec.id.endswith(env_id)
    assert env.spec.max_episode_steps == (env._core.max_episode_steps or None)
    assert env.unwrapped is env
    check_space(env.observation_space)
    check_space(env.action_space)
    sig = inspect.signature(env.reset)
    assert "seed" in sig.parameters and "options" in sig.parameters

    out = env.reset(seed=7)
    assert isinstance(out, tuple) and len(out) == 2
    obs, info = out
    assert isinstance(info, dict)
    assert isinstance(obs, np.ndarray) and obs.dtype == env.observation_space.dtype
    assert obs.shape == env.observation_space.shape
    assert env.observation_space.contains(obs)
    assert env.np_random_seed == 7

    # reset(seed=s) twice: the same observation; np_random is the env's generator state.
    obs2, _ = env.reset(seed=7)
    assert np.array_equal(obs, obs2)
    g = env.np_random
    assert isinstance(g, np.random.Generator)
    assert g.bit_generator.state == env.np_random.bit_generator.state

    env.action_space.seed(11)
    for _ in range(3):
        res = env.step(env.action_space.sample())
        assert isinstance(res, tuple) and len(res) == 5
        obs, reward, terminated, truncated, info = res
        assert obs.dtype == env.observation_space.dtype and obs.shape == env.observation_space.shape
        assert env.observation_space.contains(obs)
        assert type(reward) is float and np.isfinite(reward)
        assert type(terminated) is bool and type(truncated) is bool
        assert isinstance(info, dict)
        if terminated or truncated:
            break
    env.close()
    env.close()  # close twice is fine, as Gymnasium's


# The slow env's determinism is checked over fewer steps (CarRacing renders every frame).
@pytest.mark.parametrize("env_id", IDS)
def test_seeding_determinism(env_id):
    steps = 3 if env_id.startswith("CarRacing") else 20
    a, b = erts.make(env_id), erts.make(env_id)
    oa, _ = a.reset(seed=123)
    ob, _ = b.reset(seed=123)
    assert np.array_equal(oa, ob)
    a.action_space.seed(5)
    b.action_space.seed(5)
    for _ in range(steps):
        ra, rb = a.step(a.action_space.sample()), b.step(b.action_space.sample())
        assert np.array_equal(ra[0], rb[0]) and ra[1:4] == rb[1:4]
        if ra[2] or ra[3]:
            break
    # Another seed gives another start (every env draws its initial state or its terrain).
    oc, _ = a.reset(seed=124)
    assert not np.array_equal(oc, oa)


def test_np_random_predicts_the_envs_next_draws():
    # CartPole's reset draws uniform(-0.05, 0.05, size=4) from np_random (cartpole.py): the
    # Generator np_random returns draws the same values as the env's next unseeded reset.
    env = erts.make("CartPole-v1")
    env.reset(seed=42)
    expected = env.np_random.uniform(low=-0.05, high=0.05, size=(4,)).astype(np.float32)
    obs, _ = env.reset()
    assert np.array_equal(obs, expected)
    assert np.array_equal(env.reset(seed=5)[0],
                          np.random.default_rng(5).uniform(-0.05, 0.05, size=(4,)).astype(np.float32))


def out_of_space_actions(space):
    if isinstance(space, spaces.Discrete):
        n = int(space.n)
        return [(n, ValueError), (-1, ValueError), (np.int64(n), ValueError), (0.0, TypeError),
                (np.float32(0), TypeError), (np.array([0]), TypeError), ("0", TypeError),
                (None, TypeError)]
    shape = space.shape
    return [
        (np.zeros((1,) + shape, np.float32), ValueError),
        (np.zeros(shape[:-1] + (shape[-1] + 1,), np.float32), ValueError),
        (np.zeros(shape, np.complex64), TypeError),
        (np.full(shape, "a"), TypeError),
        (np.full(shape, None, dtype=object), TypeError),
        (np.full(shape, np.nan, np.float32), ValueError),
        (np.full(shape, np.inf), ValueError),
        (np.full(shape, 1e300), ValueError),
    ]


@pytest.mark.parametrize("env_id", IDS)
def test_actions_outside_the_space_are_refused(env_id):
    env = erts.make(env_id)
    obs, _ = env.reset(seed=1)
    for action, error in out_of_space_actions(env.action_space):
        with pytest.raises(error) as e:
            env.step(action)
        assert str(e.value), f"{action!r}: no message"
        assert env.elapsed_steps == 0, f"{action!r} stepped the env"
    # The env is untouched: a valid step still gives what a fresh env gives.
    fresh = erts.make(env_id)
    fresh.reset(seed=1)
    a = env.action_space.sample()
    assert np.array_equal(env.step(a)[0], fresh.step(a)[0])


def test_discrete_accepts_python_and_numpy_ints():
    env = erts.make("CartPole-v1")
    for a in (1, np.int64(1), np.int32(0), np.uint8(1), np.array(0), True):
        env.reset(seed=0)
        env.step(a)


def test_box_accepts_array_likes_of_the_shape():
    env = erts.make("BipedalWalker-v3")
    env.reset(seed=0)
    for a in ([0.1, 0.2, 0.3, 0.4], (0, 0, 0, 1), np.zeros(4), np.zeros(4, np.int8),
              np.zeros((8,), np.float32)[::2]):
        env.step(a)


def test_params_are_the_cpp_schema():
    env = erts.make("CartPole-v1", max_episode_steps=5)
    assert env.spec.max_episode_steps == 5
    env.reset(seed=0)
    flags = [env.step(i % 2)[3] for i in range(5)]
    assert flags == [False] * 4 + [True]
    assert erts.make("LunarLander-v3", enable_wind=True, wind_power=np.float64(5.0)).params["wind_power"] == "5"
    names = [p["name"] for p in erts.env_schema("CarRacing-v3")]
    assert "render" in names and "max_episode_steps" in names
    assert erts.make("Pendulum-v1", integrator="cvode").params["integrator"] == "cvode"


def test_render_car_racing_frame_is_its_observation():
    env = erts.make("CarRacing-v3", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (96, 96, 3)
    assert obs.dtype == np.uint8 and env.observation_space.dtype == np.uint8  # as Gymnasium's
    assert np.array_equal(frame, obs)
    obs, *_ = env.step(np.array([0.0, 1.0, 0.0], np.float32))
    assert np.array_equal(env.render(), obs)
    # the grayscale, resized, stacked form is pixels too
    small = erts.make("CarRacing-v3", render="fast", grayscale=True, resize=64, frame_stack=2)
    obs, _ = small.reset(seed=0)
    assert obs.dtype == np.uint8 and obs.shape == (64, 64, 2) == small.observation_space.shape


def test_render_elsewhere_is_not_implemented():
    env = erts.make("CartPole-v1")
    env.reset(seed=0)
    with pytest.raises(NotImplementedError, match="CarRacing-v3 only"):
        env.render()
    with pytest.raises(ValueError, match="render_mode"):
        erts.make("CartPole-v1", render_mode="rgb_array")


def test_gymnasium_check_env():
    gymnasium = pytest.importorskip(
        "gymnasium", reason="gymnasium is not installed: its check_env cannot run here")
    from gymnasium.utils.env_checker import check_env

    for env_id in IDS:
        check_env(erts.make(env_id), skip_render_check=True)
        env = gymnasium.make(f"erts/{env_id}")
        env.reset(seed=0)
        env.step(env.action_space.sample())
