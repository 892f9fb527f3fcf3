# The paper's Table 3: GRPO on CartPole-v1 (150 iterations) and MountainCar-v0 (200 iterations,
# no reward shaping), group size 20, five temperature strategies, 10 seeds.
#
# Peak = the best group-mean return over the iterations (the paper's 406.1 or -153.2 are no
# single episode's return). Final tau = the tau the last group was sampled with.
# The ERTS temperatures read one group's signal: window 1, so that the tau of iteration i
# comes from group i-1 alone.
#
# Cost: 100 trials, 99.3M env steps; its report, docs/paper-run/table3-grpo/report.md, gives
# 243.7 s of trial wall time for them, about 2 min on 2 workers. Part of `make study`; alone:
#   build/erts run manifests/table3_grpo.yaml
# Report: docs/paper-run/table3-grpo/; docs/results.md.
study: table3-grpo
title: "GRPO + ERTS (Table 3): CartPole-v1 150 iterations, MountainCar-v0 200 iterations, G = 20"
include: [defaults/grpo.yaml]
base:
  env: {id: CartPole-v1}
  temperature: {type: fixed, tau: 1.0}
  budget: {iterations: 150, wall_s: 1800}
design:
  type: grid
  factors:
    env:
      levels:
        CartPole-v1: {env: {id: CartPole-v1}, budget.iterations: 150}
        MountainCar-v0: {env: {id: MountainCar-v0}, budget.iterations: 200}
    strategy:
      levels:
        "Fixed tau=1.0": {temperature: {type: fixed, tau: 1.0}}
        "Fixed tau=0.5": {temperature: {type: fixed, tau: 0.5}}
        "Anneal 2.0 -> 0.3": {temperature: {type: linear_anneal, tau_start: 2.0, tau_end: 0.3}}
        "ERTS-variance (kappa=50)":
          {temperature: {type: erts_variance, kappa: 50, tau_min: 0.3, tau_max: 2.0, window: 1}}
        "ERTS-advantage (kappa=0.5)":
          {temperature: {type: erts_advantage, kappa: 0.5, tau_min: 0.3, tau_max: 2.0, window: 1}}
seeds: 10
eval: {every: 0}
metrics:
  - peak(group_mean_return)
  - final(tau)
  - "mean_last(20, mean_abs_adv)"
  - "mean_last(20, reward_std)"
report:
  tables:
    - name: table3
      title: "GRPO + ERTS (paper Table 3): peak group-mean return and final tau, {seeds} seeds"
      rows: strategy
      row_header: Strategy
      group_by: env
      baseline: "Anneal 2.0 -> 0.3"
      columns:
        - {metric: peak(group_mean_return), label: Peak}
        - {metric: final(tau), label: Final tau, digits: 3}
      paper:
        CartPole-v1:
          "Fixed tau=1.0": {peak(group_mean_return): 446.2, final(tau): 1.000}
          "Fixed tau=0.5": {peak(group_mean_return): 479.0, final(tau): 0.500}
          "Anneal 2.0 -> 0.3": {peak(group_mean_return): 500.0, final(tau): 0.311}
          "ERTS-variance (kappa=50)": {peak(group_mean_return): 406.1, final(tau): 1.275}
          "ERTS-advantage (kappa=0.5)": {peak(group_mean_return): 500.0, final(tau): 1.340}
        MountainCar-v0:
          "Fixed tau=1.0": {peak(group_mean_return): -151.0, final(tau): 1.000}
          "Fixed tau=0.5": {peak(group_mean_return): -153.2, final(tau): 0.500}
          "Anneal 2.0 -> 0.3": {peak(group_mean_return): -155.7, final(tau): 0.308}
          "ERTS-variance (kappa=50)": {peak(group_mean_return): -153.7, final(tau): 0.541}
          "ERTS-advantage (kappa=0.5)": {peak(group_mean_return): -155.7, final(tau): 1.341}
    - name: table3_signals
      title: "GRPO signals over the last 20 iterations (mean |A| and reward std)"
      rows: strategy
      row_header: Strategy
      group_by: env
      columns:
        - {metric: "mean_last(20, mean_abs_adv)", label: "mean |A|", digits: 3}
        - {metric: "mean_last(20, reward_std)", label: reward std, digits: 2}
  plots:
    - {type: learning_curve, curve: group_mean_return, split: env.id, xlabel: iteration}
    - {type: trace, curve: tau, beside: signal, split: env.id, xlabel: iteration}
