# REINFORCE (Williams 1992) on CartPole-v1 with the settings of PyTorch's examples
# reinforce.py (one episode per update, gamma 0.99, Adam lr 1e-2, standardised returns, a
# 128-unit ReLU policy: the agent's defaults; components/agents/reinforce.hpp names where they
# depart from it), its own softmax policy (tau 1) against ERTS on the spread of the
# returns-to-go (mean_abs_advantage), 100,000 env steps, 10 seeds. ERTS's kappa 10 is near the
# middle of that signal's range here: about 2-5 over the first episodes, a median of 15-19 over
# a trial (measured in this study's ERTS cell).
# Cost: 2.6 s of trial wall time for the 20 trials. The learn check of
# tests/learn/reinforce_learn_test.cpp runs its first cell.
#   build/erts run manifests/reinforce_cartpole.yaml
study: reinforce-cartpole
title: "REINFORCE on CartPole-v1 (PyTorch's reinforce.py settings, 100k env steps, {seeds} seeds)"
base:
  env: {id: CartPole-v1}
  agent: {type: reinforce}
  budget: {env_steps: 100000}
design:
  type: variants
  variants:
    "REINFORCE": {}
    "ERTS": {temperature: {type: erts, signal: mean_abs_advantage, tau_min: 0.5, tau_max: 1.5,
                           kappa: 10}}
seeds: 10
eval: {every: 0}
metrics: ["best_rolling_mean(50, return)", "mean_last(50, return)"]
report:
  plots: [learning_curve(return)]
