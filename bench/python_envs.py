#!/usr/bin/env python3
"""Env steps per second from Python, one core: a single env (erts.make, one step() call per
step) and a vector of 16 (erts.vector.make, one call per 16 steps), against the same build's
C++ loop (erts._erts.cpp_env_loop: bench/envs_bench.cpp's loop of Env::step with pre-drawn
random actions, reset on terminated/truncated) measured in the same run.

Python's actions are pre-drawn too (numpy, before the timed loop), so the figures are the cost
of the binding and the env, not of drawing actions. Times are the thread's CPU time
(time.thread_time), steadier than wall time when other work shares the machine; each figure is
the best of --rounds rounds, the three loops taking turns. Usage (from the repository root):

    PYTHONPATH=build/python /usr/bin/python3 bench/python_envs.py [--seconds S] [--envs ID ...]
"""

import argparse
import os
import platform
import time

import numpy as np

import erts

DEFAULT_ENVS = ["CartPole-v1", "BipedalWalker-v3", "CarRacing-v3"]
N_VEC = 16
N_ACTIONS = 4096  # actions cycled, as bench/envs_bench.cpp does


def actions_for(space, n, rng):
    if isinstance(space, erts.spaces.Discrete):
        return [int(a) for a in rng.integers(0, int(space.n), size=n)]
    return list(rng.uniform(space.low, space.high, size=(n,) + space.shape).astype(np.float32))


def timed(run, seconds):
    """Repeats run(k) with growing k until it takes `seconds` of CPU; returns steps per second."""
    k = 64
    while True:
        t0 = time.thread_time()
        steps = run(k)
        dt = time.thread_time() - t0
        if dt >= seconds:
            return steps / dt
        k = max(k * 2, int(k * seconds / max(dt, 1e-6) * 1.2))


def single_loop(env_id):
    env = erts.make(env_id)
    acts = actions_for(env.action_space, N_ACTIONS, np.random.default_rng(2024))
    env.reset(seed=0)
    step, reset = env.step, env.reset

    def run(k):
        for t in range(k):
            _, _, term, trunc, _ = step(acts[t & (N_ACTIONS - 1)])
            if term or trunc:
                reset()
        return k

    return run


def vector_loop(env_id):
    venv = erts.vector.make(env_id, N_VEC)
    rng = np.random.default_rng(2024)
    space = venv.single_action_space
    if isinstance(space, erts.spaces.Discrete):
        acts = rng.integers(0, int(space.n), size=(N_ACTIONS // N_VEC, N_VEC))
    else:
        acts = rng.uniform(space.low, space.high, size=(N_ACTIONS // N_VEC, N_VEC) + space.shape).astype(np.float32)
    venv.reset(seed=0)
    step, m = venv.step, len(acts)

    def run(k):
        for t in range(k):
            step(acts[t % m])
        return k * N_VEC

    return run


def cpp_loop(env_id):
    def run(k):
        erts._erts.cpp_env_loop(env_id, {}, k, 0)
        return k

    return run


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=2.0, help="time per measurement (default 2)")
    p.add_argument("--rounds", type=int, default=3, help="rounds, best one kept (default 3)")
    p.add_argument("--envs", nargs="+", default=DEFAULT_ENVS)
    a = p.parse_args()
    print(f"CPU: {cpu_name()}; {os.cpu_count()} logical CPUs; Python {platform.python_version()}; "
          f"numpy {np.__version__}; one thread; CPU time, best of {a.rounds} rounds of {a.seconds} s")
    print(f"{'env':<20}{'C++ loop':>14}{'Python single':>16}{'ratio':>8}"
          f"{'Python vec16':>15}{'ratio':>8}   (env steps/s)")
    for env_id in a.envs:
        loops = [cpp_loop(env_id), single_loop(env_id), vector_loop(env_id)]
        best = [0.0, 0.0, 0.0]
        for _ in range(a.rounds):
            for i, run in enumerate(loops):
                best[i] = max(best[i], timed(run, a.seconds))
        cpp, single, vec = best
        print(f"{env_id:<20}{cpp:>14,.0f}{single:>16,.0f}{single / cpp:>8.2f}"
              f"{vec:>15,.0f}{vec / cpp:>8.2f}", flush=True)


if __name__ == "__main__":
    main()
