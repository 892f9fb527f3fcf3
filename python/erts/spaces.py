"""Observation and action spaces of erts's envs.

With Gymnasium importable these are ``gymnasium.spaces.Box``, ``Discrete`` and
``MultiDiscrete`` themselves. Without it, the classes below stand in for them: the same
attributes (``low``, ``high``, ``shape``, ``dtype``, ``n``, ``start``, ``nvec``) and the same
``sample()``, ``seed()`` and ``contains()`` as Gymnasium 1.x's (gymnasium/spaces/box.py,
discrete.py, multi_discrete.py), drawing from a numpy ``Generator`` seeded as
``gymnasium.utils.seeding.np_random`` seeds one.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

try:  # Gymnasium's own spaces where Gymnasium is installed
    import gymnasium as _gym
except ImportError:  # pragma: no cover - depends on the machine
    _gym = None

__all__ = ["Box", "Discrete", "MultiDiscrete", "Space", "batch_space", "HAVE_GYMNASIUM"]

HAVE_GYMNASIUM = _gym is not None


def _np_random(seed: Optional[int]):
    """gymnasium.utils.seeding.np_random: (Generator(PCG64(SeedSequence(seed))), its seed)."""
    if seed is not None and not (isinstance(seed, (int, np.integer)) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    seq = np.random.SeedSequence(None if seed is None else int(seed))
    return np.random.Generator(np.random.PCG64(seq)), seq.entropy


class _Space:
    """The part of gymnasium.spaces.Space the stand-ins share: a lazily seeded np_random."""

    def __init__(self, shape, dtype, seed=None):
        self._shape = None if shape is None else tuple(shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self):
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> list:
        self._np_random, used = _np_random(seed)
        return [used]

    def __contains__(self, x) -> bool:
        return self.contains(x)


class _Box(_Space):
    """gymnasium.spaces.Box for float dtypes: low <= x <= high elementwise."""

    def __init__(self, low, high, shape: Optional[Sequence[int]] = None, dtype=np.float32, seed=None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) else np.shape(high)
        shape = tuple(int(d) for d in shape)
        self.low = np.full(shape, low, dtype=dtype) if np.ndim(low) == 0 else np.asarray(low, dtype=dtype)
        self.high = np.full(shape, high, dtype=dtype) if np.ndim(high) == 0 else np.asarray(high, dtype=dtype)
        if self.low.shape != shape or self.high.shape != shape:
            raise ValueError(f"Box bounds of shape {self.low.shape} / {self.high.shape}, expected {shape}")
        self.bounded_below = -np.inf < self.low
        self.bounded_above = np.inf > self.high
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner: str = "both") -> bool:
        below, above = bool(np.all(self.bounded_below)), bool(np.all(self.bounded_above))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError(f"manner is not in {{'below', 'above', 'both'}}, actual value: {manner}")

    def sample(self, mask: Any = None, probability: Any = None) -> np.ndarray:
        # Box.sample: uniform where bounded, exponential where bounded on one side, normal
        # where unbounded; float dtypes only here.
        if mask is not None or probability is not None:
            raise ValueError("Box.sample cannot be provided a mask or probability")
        high = self.high if self.dtype.kind == "f" else self.high.astype("int64") + 1
        sample = np.empty(self.shape)
        unbounded = ~self.bounded_below & ~self.bounded_above
        upp_bounded = ~self.bounded_below & self.bounded_above
        low_bounded = self.bounded_below & ~self.bounded_above
        bounded = self.bounded_below & self.bounded_above
        sample[unbounded] = self.np_random.normal(size=unbounded[unbounded].shape)
        sample[low_bounded] = self.np_random.exponential(size=low_bounded[low_bounded].shape) + self.low[low_bounded]
        sample[upp_bounded] = -self.np_random.exponential(size=upp_bounded[upp_bounded].shape) + high[upp_bounded]
        sample[bounded] = self.np_random.uniform(low=self.low[bounded], high=high[bounded], size=bounded[bounded].shape)
        if self.dtype.kind in ("i", "u", "b"):
            sample = np.floor(sample)
        return sample.astype(self.dtype)

    def contains(self, x) -> bool:
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(
            np.can_cast(x.dtype, self.dtype)
            and x.shape == self.shape
            and np.all(x >= self.low)
            and np.all(x <= self.high)
        )

    def __repr__(self) -> str:
        def short(a):
            return str(a.flat[0]) if a.size and np.all(a == a.flat[0]) else str(a)

        return f"Box({short(self.low)}, {short(self.high)}, {self.shape}, {self.dtype})"

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, _Box)
            and self.shape == other.shape
            and self.dtype == other.dtype
            and np.array_equal(self.low, other.low)
            and np.array_equal(self.high, other.high)
        )


class _Discrete(_Space):
    """gymnasium.spaces.Discrete: the integers start, ..., start + n - 1 (dtype int64)."""

    def __init__(self, n: int, seed=None, start: int = 0):
        if int(n) <= 0:
            raise ValueError(f"n (counts) have to be positive, got {n}")
        self.n = np.int64(n)
        self.start = np.int64(start)
        super().__init__((), np.int64, seed)

    def sample(self, mask: Any = None, probability: Any = None) -> np.int64:
        if mask is not None or probability is not None:
            raise ValueError("this stand-in Discrete.sample takes no mask or probability (Gymnasium's does)")
        return self.start + self.np_random.integers(self.n)

    def contains(self, x) -> bool:
        if isinstance(x, int):
            as_int64 = np.int64(x)
        elif isinstance(x, (np.generic, np.ndarray)) and np.issubdtype(x.dtype, np.integer) and x.shape == ():
            as_int64 = np.int64(x)
        else:
            return False
        return bool(self.start <= as_int64 < self.start + self.n)

    def __repr__(self) -> str:
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"

    def __eq__(self, other) -> bool:
        return isinstance(other, _Discrete) and self.n == other.n and self.start == other.start


class _MultiDiscrete(_Space):
    """gymnasium.spaces.MultiDiscrete: x[i] in start[i], ..., start[i] + nvec[i] - 1."""

    def __init__(self, nvec, dtype=np.int64, seed=None, start=None):
        self.nvec = np.array(nvec, dtype=dtype, copy=True)
        self.start = np.zeros(self.nvec.shape, dtype=dtype) if start is None else np.array(start, dtype=dtype)
        if np.any(self.nvec <= 0):
            raise ValueError("nvec (counts) have to be positive")
        super().__init__(self.nvec.shape, dtype, seed)

    def sample(self, mask: Any = None, probability: Any = None) -> np.ndarray:
        if mask is not None or probability is not None:
            raise ValueError("this stand-in MultiDiscrete.sample takes no mask or probability (Gymnasium's does)")
        return (self.np_random.random(self.nvec.shape) * self.nvec).astype(self.dtype) + self.start

    def contains(self, x) -> bool:
        if isinstance(x, Sequence):
            x = np.array(x)
        return bool(
            isinstance(x, np.ndarray)
            and x.shape == self.shape
            and x.dtype != object
            and np.all(self.start <= x)
            and np.all(x - self.start < self.nvec)
        )

    def __repr__(self) -> str:
        return f"MultiDiscrete({self.nvec})"

    def __eq__(self, other) -> bool:
        return isinstance(other, _MultiDiscrete) and np.array_equal(self.nvec, other.nvec)


if _gym is not None:  # pragma: no cover - depends on the machine
    from gymnasium.spaces import Box, Discrete, MultiDiscrete, Space
    from gymnasium.vector.utils import batch_space
else:
    Box, Discrete, MultiDiscrete, Space = _Box, _Discrete, _MultiDiscrete, _Space

    def batch_space(space, n: int = 1):
        """gymnasium.vector.utils.batch_space for Box and Discrete: n copies stacked."""
        if isinstance(space, _Box):
            low = np.repeat(space.low[np.newaxis], n, axis=0)
            high = np.repeat(space.high[np.newaxis], n, axis=0)
            return _Box(low, high, low.shape, space.dtype)
        if isinstance(space, _Discrete):
            return _MultiDiscrete(np.full((n,), space.n, dtype=space.dtype), dtype=space.dtype,
                                  start=np.full((n,), space.start, dtype=space.dtype))
        raise TypeError(f"cannot batch a {type(space).__name__}")


def is_pixels(d: dict) -> bool:
    """An image observation (H x W x C with bounds 0 and 255: CarRacing-v3's frames and their
    grayscale, resized and stacked forms), which Gymnasium's envs and wrappers give as uint8."""
    return (not d["discrete"] and len(d["shape"]) == 3 and np.all(np.asarray(d["low"]) == 0)
            and np.all(np.asarray(d["high"]) == 255))


def from_core(d: dict):
    """The space the C++ core describes (a dict from erts._erts): Discrete(n), a uint8 Box for
    pixels (is_pixels), else a float32 Box, the dtypes Gymnasium's envs have."""
    if d["discrete"]:
        return Discrete(int(d["n"]))
    dtype = np.uint8 if is_pixels(d) else np.float32
    return Box(low=d["low"], high=d["high"], shape=tuple(d["shape"]), dtype=dtype)
