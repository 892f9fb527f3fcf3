# Which of DQN's unstated settings move ERTS's final tau and DQN's learning speed toward the
# paper's Table 1? The paper gives none of DQN's settings. Its ERTS (kappa = 0.5)
# ends at tau 1.378 in [0.1, 2.0]; with tau = tau_min + (tau_max - tau_min) d / (d + kappa)
# (Eq. 1) that is a window-mean |TD error| d = 1.03, where ours is near 0.24 with the defaults
# of defaults/dqn.yaml. Six open settings, two levels each (the first listed
# level is the defaults' value or the one nearer them, the "low" level):
#   A loss                  Huber (delta 1, SB3) | squared (delta 1e6: never clipped, CleanRL)
#   B agent.lr              1e-3 (torch's Adam) | 2.5e-4 (CleanRL dqn.py)
#   C agent.target_update   500 (CleanRL) | 100
#   D agent.learning_starts 500 (erts's default) | 1000
#   E agent.train_freq      1 (erts's default) | 4 (SB3)
#   F torso.width           64 (SB3) | 128
# A 2^(6-1) half fraction, F = ABCDE (I = ABCDEF, resolution VI): 32 cells x 5 seeds = 160
# trials of 10,000 env steps (Table 1's budget), ERTS kappa = 0.5 as in the paper's row.
# Resolution VI: main effects are aliased with five-factor and two-way interactions with
# four-factor interactions only, so every main effect and two-way interaction is estimable
# (`erts explain` prints the alias chains). Seeds are blocks (same initial network and env
# starts in every cell of a seed).
#
# Responses: final(tau) and the typical |TD error| d at the end (mean_last(5, signal)): the
# TD-error scale the paper's final tau pins down; mean(eval_return) over the 20 evaluation
# points: learning speed (area under the learning curve / 20); peak(eval_return).
#
# Cost: 160 trials; its report, docs/dqn-protocol-factorial/report.md, gives 119.0 s of trial
# wall time for them, about 1 min on 2 workers:
#   make study MANIFEST=manifests/dqn_protocol_factorial.yaml
# Report: docs/dqn-protocol-factorial/; docs/results.md.
study: dqn-protocol-factorial
title: "DQN protocol factorial: 2^(6-1) over DQN's open settings, ERTS kappa = 0.5, CartPole-v1"
include: [defaults/dqn.yaml]
base:
  env: {id: CartPole-v1}
  temperature: {type: erts, kappa: 0.5, tau_min: 0.1, tau_max: 2.0, window: 100}
  budget: {env_steps: 10000, wall_s: 900}
design:
  type: fractional_factorial
  factors:
    loss:
      levels:
        huber: {agent.huber_delta: 1.0}
        squared: {agent.huber_delta: 1e6}
    agent.lr: [1e-3, 2.5e-4]
    agent.target_update: [500, 100]
    agent.learning_starts: [500, 1000]
    agent.train_freq: [1, 4]
    torso.width: [64, 128]
  generators: {F: ABCDE}
seeds: 5
eval: {every: 500, episodes: 10, policy: behaviour}
metrics:
  - final(tau)
  - "mean_last(5, signal)"
  - mean(eval_return)
  - peak(eval_return)
  - steps_to(eval_return > 200)
report:
  effects:
    metrics: [final(tau), "mean_last(5, signal)", mean(eval_return), peak(eval_return)]
    order: 2
    ci: auto
    interaction_plots: 2
  tables:
    - name: cells
      title: "DQN protocol factorial: every cell, 5 seeds"
      columns:
        - {metric: final(tau), label: Final tau, digits: 3}
        - {metric: "mean_last(5, signal)", label: "typical d", digits: 3, better: none}
        - {metric: mean(eval_return), label: Mean eval return}
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: steps_to(eval_return > 200), label: Steps to > 200}
  plots: []
