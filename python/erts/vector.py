"""N erts envs stepped by one C++ call, behind Gymnasium 1.x's VectorEnv API
(gymnasium/vector/vector_env.py). Where Gymnasium is importable the class subclasses
``gymnasium.vector.VectorEnv``.

``step`` returns the same preallocated numpy arrays every call, overwritten in place:
observations (num_envs, *obs_shape) float32 (uint8 for pixels), rewards float64, terminated and
truncated bool.
Copy them to keep a step's values past the next call.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _erts, spaces
from .envs import _Closing, _spec

try:
    import gymnasium as _gym
    from gymnasium.vector import AutoresetMode as _AutoresetMode
except ImportError:  # pragma: no cover - depends on the machine
    _gym = None
    _AutoresetMode = None

__all__ = ["VectorEnv", "make"]

_Base = _gym.vector.VectorEnv if _gym is not None else object
_MODES = ("next_step", "same_step")


def _mode_name(mode) -> str:
    """"next_step" / "same_step", or gymnasium.vector.AutoresetMode.NEXT_STEP / SAME_STEP."""
    name = getattr(mode, "name", mode)
    if isinstance(name, str) and name.lower() in _MODES:
        return name.lower()
    raise ValueError(f"autoreset_mode must be one of {_MODES}, got {mode!r} "
                     "(AutoresetMode.DISABLED is not supported)")


class VectorEnv(_Closing, _Base):
    """num_envs copies of one env, stepped together in C++.

    Autoreset (Gymnasium 1.x's modes):

    - ``"next_step"`` (the default, Gymnasium's): an env whose episode ended is reset by the
      next step, which returns its reset observation with reward 0 and both flags false; the
      action given to it in that step is not used.
    - ``"same_step"``: an env whose episode ends is reset in that step; the returned
      observation is the reset one, the last one is in ``info["final_obs"]`` (a
      (num_envs, *obs_shape) array whose rows are valid where ``info["_final_obs"]`` is true;
      Gymnasium gives an object array there).
    """

    def __init__(self, env_id: str, num_envs: int, autoreset_mode: Union[str, Any] = "next_step",
                 **params: Any):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs must be an integer, got {num_envs!r}")
        mode = _mode_name(autoreset_mode)
        self._core = _erts.VecEnv(env_id, int(num_envs), params, mode)
        self._id = env_id
        self.num_envs = int(num_envs)
        self.single_observation_space = spaces.from_core(self._core.observation_space)
        # Pixels (CarRacing-v3) are uint8 as Gymnasium's: the C++ batch is copied into these.
        self._pixels = spaces.is_pixels(self._core.observation_space)
        if self._pixels:
            shape = (self.num_envs, *self.single_observation_space.shape)
            self._obs_u8 = np.zeros(shape, np.uint8)
            self._final_u8 = np.zeros(shape, np.uint8)
        self.single_action_space = spaces.from_core(self._core.action_space)
        self.observation_space = spaces.batch_space(self.single_observation_space, self.num_envs)
        self.action_space = spaces.batch_space(self.single_action_space, self.num_envs)
        self.autoreset_mode = mode
        self.metadata = {"autoreset_mode": _AutoresetMode.NEXT_STEP if mode == "next_step" else _AutoresetMode.SAME_STEP} \
            if _AutoresetMode is not None else {"autoreset_mode": mode}
        self.spec = _spec(env_id, self._core.max_episode_steps, params)
        self.render_mode = None
        self.closed = False

    def reset(self, *, seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
              options: Optional[dict] = None):
        """Resets every env: ``seed`` an int seeds env i with seed + i (Gymnasium's rule), a
        list gives each env its own (None: unseeded), None seeds none."""
        if options:
            raise ValueError(f"{self._id}: reset options are not supported (got {sorted(options)})")
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            if seed < 0:
                raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset got {len(seeds)} seeds for {self.num_envs} envs")
        obs, info = self._core.reset(seeds)
        return self._to_pixels(obs, self._obs_u8) if self._pixels else obs, info

    def step(self, actions):
        """actions: (num_envs,) integers (Discrete) or (num_envs, *action_shape) numbers (Box).
        Returns (obs, rewards, terminated, truncated, info): the preallocated arrays."""
        obs, rewards, terminated, truncated, info = self._core.step(actions)
        if self._pixels:
            obs = self._to_pixels(obs, self._obs_u8)
            if "final_obs" in info:
                info["final_obs"] = self._to_pixels(info["final_obs"], self._final_u8)
        return obs, rewards, terminated, truncated, info

    @staticmethod
    def _to_pixels(obs, out):
        np.copyto(out, obs, casting="unsafe")
        return out

    def close(self, **kwargs):
        self._core.close()
        self.closed = True

    def render(self):
        raise NotImplementedError("erts's vector env does not render; use erts.make(...).render()")

    @property
    def unwrapped(self):
        return self

    def __repr__(self) -> str:
        return f"<erts.vector.VectorEnv {self._id} x {self.num_envs} ({self.autoreset_mode})>"


def make(env_id: str, num_envs: int, autoreset_mode: Union[str, Any] = "next_step", **params: Any) -> VectorEnv:
    """num_envs envs of ``env_id`` with the same parameters (checked by the C++ schema)."""
    return VectorEnv(env_id, num_envs, autoreset_mode=autoreset_mode, **params)


def _gymnasium_vector_entry(env_id: str, num_envs: int = 1, **kwargs: Any) -> VectorEnv:
    """gymnasium.make_vec's vector entry point of "erts/<id>"."""
    if kwargs.pop("render_mode", None) is not None:
        raise ValueError("erts's vector env does not render")
    mode = kwargs.pop("autoreset_mode", "next_step")
    return VectorEnv(env_id, num_envs, autoreset_mode=mode, **kwargs)
