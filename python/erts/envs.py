"""One erts env behind Gymnasium 1.x's Env API (gymnasium/core.py).

The physics, seeding, TimeLimit truncation and action checks are the C++ env's
(envs/env.hpp); this class only shapes them as Gymnasium's ``reset`` and ``step``. Where
Gymnasium is importable the class subclasses ``gymnasium.Env``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from . import _erts, spaces

try:
    import gymnasium as _gym
except ImportError:  # pragma: no cover - depends on the machine
    _gym = None

__all__ = ["Env", "EnvSpec", "make", "env_ids"]

_Base = _gym.Env if _gym is not None else object

# Gymnasium's car_racing.py metadata (render_fps 50, FPS); the frame is its state_pixels one.
_CAR_RACING_FPS = 50


def env_ids() -> list:
    """Every env id of the C++ registry (envs/registry.hpp), in its order."""
    return list(_erts.env_ids())


@dataclass
class EnvSpec:
    """What gymnasium.envs.registration.EnvSpec says of an env: its id, TimeLimit and kwargs."""

    id: str
    max_episode_steps: Optional[int]
    kwargs: dict = field(default_factory=dict)
    entry_point: str = "erts:make"


def _spec(env_id: str, max_episode_steps: int, kwargs: dict):
    limit = max_episode_steps if max_episode_steps > 0 else None  # 0: no limit (envs/env.hpp)
    if _gym is not None:  # pragma: no cover - depends on the machine
        from gymnasium.envs.registration import EnvSpec as GymSpec

        return GymSpec(id=f"erts/{env_id}", entry_point="erts.envs:_gymnasium_entry",
                       max_episode_steps=limit, kwargs={"env_id": env_id, **kwargs})
    return EnvSpec(id=env_id, max_episode_steps=limit, kwargs=dict(kwargs))


class _Closing:
    """``with erts.make(...) as env:`` closes the env at the block's end (as Gymnasium's Env
    and VectorEnv do), for the envs and vector envs of this package with or without Gymnasium."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class Env(_Closing, _Base):
    """An erts env: ``reset(seed=None, options=None) -> (obs, info)`` and
    ``step(action) -> (obs, reward, terminated, truncated, info)``.

    Observations are new arrays of ``observation_space.shape`` and dtype: float32, or uint8
    for pixels (CarRacing-v3's frames, whose values the C++ env holds as exact floats 0-255). Discrete actions are
    Python or numpy integers; Box actions array-likes of the action shape, rounded to float32.
    A wrong action raises TypeError (a type that is not one) or ValueError (shape, range, a
    non-finite value) and leaves the env as it was. Stepping before the first reset, after the
    episode ended (terminated or truncated) or after close() raises RuntimeError.
    """

    def __init__(self, env_id: str, render_mode: Optional[str] = None, **params: Any):
        self._core = _erts.Env(env_id, params)
        self._id = env_id
        self.observation_space = spaces.from_core(self._core.observation_space)
        self.action_space = spaces.from_core(self._core.action_space)
        self._pixels = spaces.is_pixels(self._core.observation_space)
        can_render = self._core.can_render
        self.metadata = {"render_modes": ["rgb_array"] if can_render else [],
                         "render_fps": _CAR_RACING_FPS if can_render else None}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r} is not available for {env_id}: "
                + ("only 'rgb_array'" if can_render else "erts draws frames for CarRacing-v3 only"))
        self.render_mode = render_mode
        self.spec = _spec(env_id, self._core.max_episode_steps, params)
        self._seed = None

    # Gymnasium's Env API -----------------------------------------------------------------
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Gymnasium's reset: a seed re-seeds the env's generator (numpy default_rng(seed)),
        no seed continues it (the first unseeded reset draws from OS entropy)."""
        if options:
            raise ValueError(f"{self._id}: reset options are not supported (got {sorted(options)})")
        obs = self._obs(self._core.reset(seed))
        if seed is not None:
            self._seed = int(seed)
        elif self._seed is None:
            self._seed = -1  # Gymnasium's np_random_seed when the seed is not known
        return obs, {}

    def step(self, action):
        obs, reward, terminated, truncated, info = self._core.step(action)
        return self._obs(obs), reward, terminated, truncated, info

    def _obs(self, obs):
        return obs.astype(np.uint8) if self._pixels else obs

    def render(self):
        """CarRacing: the current frame, uint8 (96, 96, 3) RGB, which is Gymnasium's
        "state_pixels" frame (the observation as bytes); Gymnasium's larger "rgb_array" window
        with its indicators is not drawn. Other envs have no frame: NotImplementedError."""
        if self._core.closed:
            raise RuntimeError(f"{self._id}: the env is closed")
        if not self._core.can_render:
            raise NotImplementedError(
                f"{self._id} has no frame to render: erts draws frames for CarRacing-v3 only "
                "(the C++ envs of the other ids have no renderer)")
        return self._core.render()

    def close(self):
        self._core.close()

    @property
    def np_random(self) -> np.random.Generator:
        """A numpy Generator (PCG64) holding a copy of the env's C++ generator state as it is
        now: its next draws are the ones the env would draw next. Drawing from it does not
        advance the env's generator; seed the env with reset(seed=...)."""
        g = np.random.Generator(np.random.PCG64())
        g.bit_generator.state = self._core.generator_state()
        return g

    @np_random.setter
    def np_random(self, value):
        raise AttributeError("an erts env draws from its C++ generator: seed it with reset(seed=...)")

    @property
    def np_random_seed(self) -> int:
        """The seed of the last seeded reset; -1 when unknown (Gymnasium's convention)."""
        return -1 if self._seed is None else self._seed

    @property
    def unwrapped(self):
        return self

    # erts's own ----------------------------------------------------------------------------
    @property
    def id(self) -> str:
        return self._id

    @property
    def elapsed_steps(self) -> int:
        return self._core.elapsed_steps

    @property
    def params(self) -> dict:
        """Every parameter as the C++ schema resolved it (defaults filled in), as text."""
        return dict(self._core.params)

    def __repr__(self) -> str:
        return f"<erts.Env {self._id}>"

    __str__ = __repr__


def make(env_id: str, **params: Any) -> Env:
    """One env of the C++ registry. Keyword arguments are the env's parameters, checked by its
    C++ schema (``erts list envs`` shows them; a bad id or parameter raises ValueError with the
    C++ message), and ``render_mode`` (None, or "rgb_array" for CarRacing-v3)."""
    render_mode = params.pop("render_mode", None)
    return Env(env_id, render_mode=render_mode, **params)


def _gymnasium_entry(env_id: str, render_mode: Optional[str] = None, **params: Any) -> Env:
    """gymnasium.make's entry point of "erts/<id>"."""
    return Env(env_id, render_mode=render_mode, **params)
