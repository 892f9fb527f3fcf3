# CI smoke study: CartPole-v1 DQN, three temperature strategies x 2 seeds, 2,000 env steps each.
# Runs in a few seconds; ctest runs it, verifies it (`erts verify`) and compares its digests
# with tests/golden/smoke_digests.json (scripts/update-goldens rewrites them on purpose).
study: smoke
title: "Smoke: CartPole-v1 DQN (2,000 steps)"
include: [defaults/dqn.yaml]
base:
  env: {id: CartPole-v1}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0, window: 100}
  budget: {env_steps: 2000, wall_s: 120}
design:
  type: variants
  variants:
    "Fixed tau=1.0": {temperature: {type: fixed, tau: 1.0}}
    "Anneal 2.0 -> 0.1": {temperature: {type: linear_anneal, tau_start: 2.0, tau_end: 0.1}}
    "ERTS (kappa=2.0)": {}
seeds: 2
eval: {every: 500, episodes: 5, policy: behaviour}
metrics: [peak(eval_return), steps_to(eval_return > 25), final(tau)]
report:
  tables:
    - name: smoke
      title: "Smoke: CartPole-v1 DQN (2,000 steps)"
      row_header: Strategy
      columns:
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: "steps_to(eval_return > 25)", label: Steps to > 25}
        - {metric: final(tau), label: Final tau, digits: 3}
