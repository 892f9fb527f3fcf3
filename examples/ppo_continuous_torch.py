#!/usr/bin/env python3
"""PPO for continuous actions in PyTorch on erts's BipedalWalker-v3, 16 envs stepped by one C++
call (erts.vector.make). The structure is CleanRL's ppo_continuous_action.py (Huang et al.,
"CleanRL", JMLR 2022): the same Agent (two 64-unit tanh MLPs, orthogonal init, a state-free
log std), rollout, GAE, clipped surrogate and value losses, annealed learning rate; CleanRL's
defaults unless a comment says otherwise.

What CleanRL takes from Gymnasium wrappers is written out here, since the script does not need
Gymnasium: RecordEpisodeStatistics (episode returns and lengths), ClipAction, and
NormalizeObservation / NormalizeReward with their clips at 10 (RunningMeanStd below follows
gymnasium/wrappers/utils.py). The vector env runs in same-step autoreset mode, the semantics
CleanRL's loop was written for (the observation after a final step is the next episode's).

    PYTHONPATH=build/python /usr/bin/python3 examples/ppo_continuous_torch.py --total-timesteps 65536

docs/python.md gives the measured speed.
"""

import argparse
import random
import time
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn as nn
import torch.optim as optim
from torch.distributions.normal import Normal

import erts


@dataclass
class Args:
    env_id: str = "BipedalWalker-v3"
    seed: int = 1
    torch_deterministic: bool = True
    threads: int = 1                 # torch intra-op threads (CleanRL leaves torch's default)
    total_timesteps: int = 1_000_000
    learning_rate: float = 3e-4
    num_envs: int = 16               # CleanRL: 1
    num_steps: int = 128             # CleanRL: 2048 with 1 env; 16 x 128 = 2048 steps a rollout
    anneal_lr: bool = True
    gamma: float = 0.99
    gae_lambda: float = 0.95
    num_minibatches: int = 32
    update_epochs: int = 10
    norm_adv: bool = True
    clip_coef: float = 0.2
    clip_vloss: bool = True
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float = None


def parse_args() -> Args:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for name, default in vars(Args()).items():
        flag = "--" + name.replace("_", "-")
        if isinstance(default, bool):
            p.add_argument(flag, type=lambda s: s.lower() in ("1", "true", "yes"), default=default)
        else:
            p.add_argument(flag, type=type(default) if default is not None else float, default=default)
    return Args(**vars(p.parse_args()))


class RunningMeanStd:
    """Running mean and variance (parallel algorithm), as gymnasium/wrappers/utils.py."""

    def __init__(self, shape=(), epsilon=1e-4):
        self.mean = np.zeros(shape, np.float64)
        self.var = np.ones(shape, np.float64)
        self.count = epsilon

    def update(self, x):
        batch_mean, batch_var, batch_count = np.mean(x, axis=0), np.var(x, axis=0), x.shape[0]
        delta = batch_mean - self.mean
        tot = self.count + batch_count
        self.mean = self.mean + delta * batch_count / tot
        m2 = self.var * self.count + batch_var * batch_count + delta ** 2 * self.count * batch_count / tot
        self.var = m2 / tot
        self.count = tot


def layer_init(layer, std=np.sqrt(2), bias_const=0.0):
    torch.nn.init.orthogonal_(layer.weight, std)
    torch.nn.init.constant_(layer.bias, bias_const)
    return layer


class Agent(nn.Module):
    def __init__(self, obs_dim, act_dim):
        super().__init__()
        self.critic = nn.Sequential(
            layer_init(nn.Linear(obs_dim, 64)), nn.Tanh(),
            layer_init(nn.Linear(64, 64)), nn.Tanh(),
            layer_init(nn.Linear(64, 1), std=1.0))
        self.actor_mean = nn.Sequential(
            layer_init(nn.Linear(obs_dim, 64)), nn.Tanh(),
            layer_init(nn.Linear(64, 64)), nn.Tanh(),
            layer_init(nn.Linear(64, act_dim), std=0.01))
        self.actor_logstd = nn.Parameter(torch.zeros(1, act_dim))

    def get_value(self, x):
        return self.critic(x)

    def get_action_and_value(self, x, action=None):
        mean = self.actor_mean(x)
        std = torch.exp(self.actor_logstd.expand_as(mean))
        probs = Normal(mean, std)
        if action is None:
            action = probs.sample()
        return action, probs.log_prob(action).sum(1), probs.entropy().sum(1), self.critic(x)


def main():
    args = parse_args()
    batch_size = args.num_envs * args.num_steps
    minibatch_size = batch_size // args.num_minibatches
    num_iterations = args.total_timesteps // batch_size

    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.backends.cudnn.deterministic = args.torch_deterministic
    torch.set_num_threads(args.threads)
    device = torch.device("cpu")

    envs = erts.vector.make(args.env_id, args.num_envs, autoreset_mode="same_step")
    obs_space, act_space = envs.single_observation_space, envs.single_action_space
    assert isinstance(act_space, erts.spaces.Box), "only continuous action space is supported"
    obs_dim, act_dim = int(np.prod(obs_space.shape)), int(np.prod(act_space.shape))
    low, high = act_space.low, act_space.high

    # NormalizeObservation / NormalizeReward (gamma) with clips at 10, as CleanRL's wrappers.
    obs_rms, ret_rms = RunningMeanStd((obs_dim,)), RunningMeanStd(())
    disc_return = np.zeros(args.num_envs)

    def norm_obs(o):
        obs_rms.update(o)
        return np.clip((o - obs_rms.mean) / np.sqrt(obs_rms.var + 1e-8), -10, 10).astype(np.float32)

    def norm_reward(r, done):
        nonlocal disc_return
        disc_return = disc_return * args.gamma * (1 - done) + r
        ret_rms.update(disc_return)
        return np.clip(r / np.sqrt(ret_rms.var + 1e-8), -10, 10)

    agent = Agent(obs_dim, act_dim).to(device)
    optimizer = optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)

    obs = torch.zeros((args.num_steps, args.num_envs, obs_dim)).to(device)
    actions = torch.zeros((args.num_steps, args.num_envs, act_dim)).to(device)
    logprobs = torch.zeros((args.num_steps, args.num_envs)).to(device)
    rewards = torch.zeros((args.num_steps, args.num_envs)).to(device)
    dones = torch.zeros((args.num_steps, args.num_envs)).to(device)
    values = torch.zeros((args.num_steps, args.num_envs)).to(device)

    global_step = 0
    start_time = time.time()
    env_time = 0.0
    o, _ = envs.reset(seed=args.seed)
    next_obs = torch.tensor(norm_obs(o.reshape(args.num_envs, -1)))
    next_done = torch.zeros(args.num_envs)
    ep_return, ep_length = np.zeros(args.num_envs), np.zeros(args.num_envs, np.int64)
    finished = []

    for iteration in range(1, num_iterations + 1):
        if args.anneal_lr:
            frac = 1.0 - (iteration - 1.0) / num_iterations
            optimizer.param_groups[0]["lr"] = frac * args.learning_rate

        for step in range(args.num_steps):
            global_step += args.num_envs
            obs[step] = next_obs
            dones[step] = next_done
            with torch.no_grad():
                action, logprob, _, value = agent.get_action_and_value(next_obs)
                values[step] = value.flatten()
            actions[step] = action
            logprobs[step] = logprob

            t0 = time.perf_counter()
            o, r, term, trunc, _ = envs.step(np.clip(action.numpy(), low, high))  # ClipAction
            env_time += time.perf_counter() - t0
            done = np.logical_or(term, trunc)
            ep_return += r
            ep_length += 1
            for i in np.flatnonzero(done):  # RecordEpisodeStatistics
                finished.append((ep_return[i], ep_length[i]))
                ep_return[i], ep_length[i] = 0.0, 0
            rewards[step] = torch.tensor(norm_reward(r, done), dtype=torch.float32)
            next_obs = torch.tensor(norm_obs(o.reshape(args.num_envs, -1)))
            next_done = torch.tensor(done, dtype=torch.float32)

        with torch.no_grad():  # GAE
            next_value = agent.get_value(next_obs).reshape(1, -1)
            advantages = torch.zeros_like(rewards)
            lastgaelam = 0
            for t in reversed(range(args.num_steps)):
                if t == args.num_steps - 1:
                    nextnonterminal, nextvalues = 1.0 - next_done, next_value
                else:
                    nextnonterminal, nextvalues = 1.0 - dones[t + 1], values[t + 1]
                delta = rewards[t] + args.gamma * nextvalues * nextnonterminal - values[t]
                advantages[t] = lastgaelam = delta + args.gamma * args.gae_lambda * nextnonterminal * lastgaelam
            returns = advantages + values

        b_obs = obs.reshape((-1, obs_dim))
        b_logprobs = logprobs.reshape(-1)
        b_actions = actions.reshape((-1, act_dim))
        b_advantages = advantages.reshape(-1)
        b_returns = returns.reshape(-1)
        b_values = values.reshape(-1)

        b_inds = np.arange(batch_size)
        clipfracs = []
        for epoch in range(args.update_epochs):
            np.random.shuffle(b_inds)
            for start in range(0, batch_size, minibatch_size):
                mb_inds = b_inds[start:start + minibatch_size]
                _, newlogprob, entropy, newvalue = agent.get_action_and_value(b_obs[mb_inds], b_actions[mb_inds])
                logratio = newlogprob - b_logprobs[mb_inds]
                ratio = logratio.exp()
                with torch.no_grad():
                    approx_kl = ((ratio - 1) - logratio).mean()
                    clipfracs += [((ratio - 1.0).abs() > args.clip_coef).float().mean().item()]
                mb_advantages = b_advantages[mb_inds]
                if args.norm_adv:
                    mb_advantages = (mb_advantages - mb_advantages.mean()) / (mb_advantages.std() + 1e-8)
                pg_loss = torch.max(-mb_advantages * ratio,
                                    -mb_advantages * torch.clamp(ratio, 1 - args.clip_coef, 1 + args.clip_coef)).mean()
                newvalue = newvalue.view(-1)
                if args.clip_vloss:
                    v_loss_unclipped = (newvalue - b_returns[mb_inds]) ** 2
                    v_clipped = b_values[mb_inds] + torch.clamp(newvalue - b_values[mb_inds], -args.clip_coef, args.clip_coef)
                    v_loss = 0.5 * torch.max(v_loss_unclipped, (v_clipped - b_returns[mb_inds]) ** 2).mean()
                else:
                    v_loss = 0.5 * ((newvalue - b_returns[mb_inds]) ** 2).mean()
                loss = pg_loss - args.ent_coef * entropy.mean() + v_loss * args.vf_coef
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
            if args.target_kl is not None and approx_kl > args.target_kl:
                break

        recent = finished[-20:]
        mean_ret = f"{np.mean([r for r, _ in recent]):8.1f}" if recent else "     n/a"
        elapsed = time.time() - start_time
        print(f"iteration {iteration}/{num_iterations} global_step={global_step} "
              f"episodes={len(finished)} mean_return(last 20)={mean_ret} "
              f"v_loss={v_loss.item():.3f} approx_kl={approx_kl.item():.4f} "
              f"SPS={int(global_step / elapsed)} env_SPS={int(global_step / env_time)}", flush=True)

    envs.close()


if __name__ == "__main__":
    main()
