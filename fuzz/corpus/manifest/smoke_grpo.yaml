# CI smoke study for GRPO: CartPole-v1, four temperature strategies (incl. both ERTS signals)
# x 2 seeds, 8 iterations of G = 8 episodes. tests/study/grpo_smoke_test.cpp runs it with
# --jobs 1 and --jobs 2 and requires identical digests, then `erts verify`.
study: smoke-grpo
title: "Smoke: CartPole-v1 GRPO (8 iterations, G = 8)"
include: [defaults/grpo.yaml]
base:
  env: {id: CartPole-v1}
  agent: {group_size: 8}
  temperature: {type: fixed, tau: 1.0}
  budget: {iterations: 8, wall_s: 120}
design:
  type: variants
  variants:
    "Fixed tau=1.0": {}
    "Anneal 2.0 -> 0.3": {temperature: {type: linear_anneal, tau_start: 2.0, tau_end: 0.3}}
    "ERTS-variance": {temperature: {type: erts_variance, kappa: 50, tau_min: 0.3, tau_max: 2.0, window: 1}}
    "ERTS-advantage": {temperature: {type: erts_advantage, kappa: 0.5, tau_min: 0.3, tau_max: 2.0, window: 1}}
seeds: 2
eval: {every: 0}
metrics: [peak(group_mean_return), final(tau)]
report:
  plots: []
