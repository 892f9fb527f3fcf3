"""erts from Python: the C++ envs behind Gymnasium 1.x's API, N of them stepped by one C++
call (``erts.vector``), and a study folder's results as pandas DataFrames (``erts.load``).

The module binds the C++ core (erts._erts); nothing is reimplemented here. docs/python.md
says how to build, import and install it, and what is not supported.
"""

from . import _erts
from . import spaces
from .envs import Env, EnvSpec, env_ids, make
from .study import Study, load
from . import vector

__all__ = ["Env", "EnvSpec", "Study", "env_ids", "env_schema", "load", "make", "spaces", "vector",
           "HAVE_GYMNASIUM"]

HAVE_GYMNASIUM = spaces.HAVE_GYMNASIUM


def env_schema(env_id: str) -> list:
    """The env's parameters as its C++ schema declares them: name, type, default, doc,
    choices, low, high (``erts list envs`` prints the same)."""
    return list(_erts.env_schema(env_id))


def _register_with_gymnasium() -> None:
    """Every registry id as "erts/<id>" in Gymnasium's registry (gymnasium.make("erts/...")).
    No TimeLimit is added by Gymnasium: the C++ env truncates at its max_episode_steps."""
    import gymnasium

    for env_id in _erts.env_ids():
        name = f"erts/{env_id}"
        if name in gymnasium.registry:
            continue
        gymnasium.register(id=name, entry_point="erts.envs:_gymnasium_entry",
                           vector_entry_point="erts.vector:_gymnasium_vector_entry",
                           kwargs={"env_id": env_id})


if HAVE_GYMNASIUM:  # pragma: no cover - depends on the machine
    _register_with_gymnasium()
