#!/usr/bin/env python3
"""DQN env steps per second: erts against a PyTorch DQN at CleanRL dqn.py's settings, on the
same machine, in one run, taking turns.

The PyTorch side is CleanRL's dqn.py loop (Huang et al., "CleanRL", JMLR 2022) written out
against erts's own CartPole-v1 through the Python module (no Gymnasium needed): a 120-84 ReLU
Q-network, Adam lr 2.5e-4, a 10,000-transition replay, batch 128, gamma 0.99, MSE loss on the
TD target of a target network copied every 500 steps, one update every 10 env steps after
10,000 random-action steps, epsilon-greedy from 1 to 0.05 over half the budget; one torch
thread. The erts side is `erts run` of the same settings (torso widths [120, 84], lr, batch,
replay, target_update, learning_starts, train_freq), with erts's own Boltzmann policy at a
fixed tau 1, Huber loss and its gradient clip at 10: the arithmetic per update is the same
up to those, and what is compared is the time of a whole training run.

Each figure is env steps per second of CPU time for the whole run (the process's own for
PyTorch, the child's for `erts run`, so other work on the machine does not count; the erts
figure includes its process start and store write, about 0.1 s). Usage, from the repository root after a
build with the Python module (python3-torch installed):

    PYTHONPATH=build/python /usr/bin/python3 bench/dqn_torch_reference.py [--steps N] [--rounds R]
"""

import argparse
import os
import random
import resource
import subprocess
import tempfile
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
import torch.optim as optim

import erts
from python_envs import cpu_name  # bench/python_envs.py, beside this script

# CleanRL dqn.py's defaults (its Args), CartPole-v1.
LR = 2.5e-4
BUFFER = 10_000
GAMMA = 0.99
TARGET_EVERY = 500
BATCH = 128
START_E, END_E, EXPLORATION_FRACTION = 1.0, 0.05, 0.5
LEARNING_STARTS = 10_000
TRAIN_FREQ = 10


class QNetwork(nn.Module):
    def __init__(self, obs_dim, n_actions):
        super().__init__()
        self.network = nn.Sequential(nn.Linear(obs_dim, 120), nn.ReLU(), nn.Linear(120, 84),
                                     nn.ReLU(), nn.Linear(84, n_actions))

    def forward(self, x):
        return self.network(x)


def linear_schedule(start_e, end_e, duration, t):
    slope = (end_e - start_e) / duration
    return max(slope * t + start_e, end_e)


def torch_dqn(total_steps, seed=1):
    """CleanRL dqn.py's training loop; returns env steps per second of this process's CPU."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)
    env = erts.make("CartPole-v1")
    obs_dim, n_actions = env.observation_space.shape[0], int(env.action_space.n)
    q = QNetwork(obs_dim, n_actions)
    optimizer = optim.Adam(q.parameters(), lr=LR)
    target = QNetwork(obs_dim, n_actions)
    target.load_state_dict(q.state_dict())
    # The replay as SB3's ReplayBuffer holds it (CleanRL uses it): preallocated arrays.
    b_obs = np.zeros((BUFFER, obs_dim), np.float32)
    b_next = np.zeros((BUFFER, obs_dim), np.float32)
    b_act = np.zeros(BUFFER, np.int64)
    b_rew = np.zeros(BUFFER, np.float32)
    b_done = np.zeros(BUFFER, np.float32)
    pos, full = 0, False
    obs, _ = env.reset(seed=seed)
    t0 = time.process_time()
    for step in range(total_steps):
        epsilon = linear_schedule(START_E, END_E, EXPLORATION_FRACTION * total_steps, step)
        if random.random() < epsilon:
            action = random.randrange(n_actions)
        else:
            with torch.no_grad():
                action = int(torch.argmax(q(torch.as_tensor(obs).unsqueeze(0)), dim=1).item())
        next_obs, reward, terminated, truncated, _ = env.step(action)
        b_obs[pos], b_next[pos], b_act[pos] = obs, next_obs, action
        b_rew[pos], b_done[pos] = reward, float(terminated)
        pos = (pos + 1) % BUFFER
        full = full or pos == 0
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset()
        if step > LEARNING_STARTS:
            if step % TRAIN_FREQ == 0:
                idx = np.random.randint(0, BUFFER if full else pos, size=BATCH)
                o = torch.as_tensor(b_obs[idx])
                n = torch.as_tensor(b_next[idx])
                with torch.no_grad():
                    target_max, _ = target(n).max(dim=1)
                    td_target = torch.as_tensor(b_rew[idx]) + GAMMA * target_max * (
                        1 - torch.as_tensor(b_done[idx]))
                old_val = q(o).gather(1, torch.as_tensor(b_act[idx]).unsqueeze(1)).squeeze()
                loss = F.mse_loss(td_target, old_val)
                optimizer.zero_grad()
                loss.backward()
                optimizer.step()
            if step % TARGET_EVERY == 0:
                target.load_state_dict(q.state_dict())  # tau 1.0: a hard copy
    return total_steps / (time.process_time() - t0)


MANIFEST = """study: dqn-cleanrl-settings
base:
  env: {{id: CartPole-v1}}
  agent: {{type: dqn, lr: 2.5e-4, batch: 128, gamma: 0.99, target_update: 500,
          learning_starts: 10000, train_freq: 10}}
  torso: {{type: mlp, widths: [120, 84], activation: relu}}
  replay: {{type: uniform, capacity: 10000}}
  temperature: {{type: fixed, tau: 1.0}}
  budget: {{env_steps: {steps}}}
design: {{type: variants, variants: {{"cleanrl settings": {{}}}}}}
seeds: 1
eval: {{every: 0}}
metrics: [mean(return)]
"""


def erts_dqn(erts_bin, total_steps, tmp):
    """`erts run` of the same settings, one job; returns env steps per second of its CPU."""
    manifest = os.path.join(tmp, "dqn.yaml")
    with open(manifest, "w") as f:
        f.write(MANIFEST.format(steps=total_steps))
    out = tempfile.mkdtemp(dir=tmp)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([erts_bin, "run", manifest, "--out", out, "--jobs", "1"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return total_steps / cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=60_000,
                    help="env steps a run (default 60000: 10000 random, then 50000 training)")
    ap.add_argument("--rounds", type=int, default=3, help="runs of each, taking turns")
    ap.add_argument("--erts", default="build/erts", help="the erts binary")
    args = ap.parse_args()
    torch.set_num_threads(1)
    print(f"CPU: {cpu_name()}; torch {torch.__version__}, 1 thread; {args.steps} env steps a run")
    t_sps, e_sps = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            e_sps.append(erts_dqn(args.erts, args.steps, tmp))
            t_sps.append(torch_dqn(args.steps))
            print(f"round {r + 1}: erts {e_sps[-1]:,.0f} env steps/s, "
                  f"PyTorch {t_sps[-1]:,.0f} env steps/s, ratio {e_sps[-1] / t_sps[-1]:.1f}x")
    ratios = [e / t for e, t in zip(e_sps, t_sps)]
    print(f"median: erts {np.median(e_sps):,.0f}, PyTorch {np.median(t_sps):,.0f} env steps/s; "
          f"erts/PyTorch, the median of the rounds' ratios: {np.median(ratios):.1f}x "
          f"({min(ratios):.1f}-{max(ratios):.1f}x)")


if __name__ == "__main__":
    main()
