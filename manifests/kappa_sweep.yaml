# The paper's central claim: kappa reads as the typical TD-error scale. Sweep kappa over
# {0.1, 0.25, 0.5, 1, 2, 4, 8} on CartPole-v1 (Table 1's setting) and shaped MountainCar-v0
# (Table 2's), 10 seeds each, and plot peak and steps-to against kappa with the measured
# typical d (the median over trials of the window mean d at the end of training) marked.
# Cost: 140 trials; its report, docs/kappa-sweep/report.md, gives 38.3 s of trial wall time
# for them, about 20 s on 2 workers:
#   make study MANIFEST=manifests/kappa_sweep.yaml
# Report: docs/kappa-sweep/; docs/results.md.
study: kappa-sweep
title: "ERTS kappa sweep on CartPole-v1 and shaped MountainCar-v0, DQN"
include: [defaults/dqn.yaml]
base:
  env: {id: CartPole-v1}
  temperature: {type: erts, kappa: 1.0, tau_min: 0.1, tau_max: 2.0, window: 100}
  budget: {env_steps: 10000, wall_s: 900}
design:
  type: grid
  factors:
    env:
      levels:
        CartPole-v1: {env: {id: CartPole-v1}, budget.env_steps: 10000}
        MountainCar-v0:
          env: {id: MountainCar-v0, reward_shaping: true, shaping_scale: 100000, shaping_gamma: 0.99}
          budget.env_steps: 15000
          temperature: {tau_min: 0.2, tau_max: 3.0}
    temperature.kappa: [0.1, 0.25, 0.5, 1, 2, 4, 8]
seeds: 10
eval: {every: 500, episodes: 10, policy: behaviour}
metrics:
  - peak(eval_return)
  - steps_to(eval_return > 200)
  - steps_to(eval_return > -100)
  - final(tau)
  - "mean_last(5, signal)"
report:
  tables:
    - name: kappa_cartpole
      title: "CartPole-v1: ERTS kappa sweep, {seeds} seeds"
      rows: temperature.kappa
      row_header: kappa
      where: {env: CartPole-v1}
      columns:
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: steps_to(eval_return > 200), label: Steps to > 200}
        - {metric: final(tau), label: Final tau, digits: 3}
        - {metric: "mean_last(5, signal)", label: "typical d", digits: 3, better: none}
    - name: kappa_mountaincar
      title: "MountainCar-v0 (shaped): ERTS kappa sweep, {seeds} seeds"
      rows: temperature.kappa
      row_header: kappa
      where: {env: MountainCar-v0}
      columns:
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: steps_to(eval_return > -100), label: Steps to > -100}
        - {metric: final(tau), label: Final tau, digits: 3}
        - {metric: "mean_last(5, signal)", label: "typical d", digits: 3, better: none}
  plots:
    - {type: sweep, metric: peak(eval_return), param: temperature.kappa, log_x: true, split: env.id, marker: "mean_last(5, signal)", name: kappa_peak}
    - {type: sweep, metric: "steps_to(eval_return > 200)", param: temperature.kappa, log_x: true, where: {env: CartPole-v1}, split: env.id, marker: "mean_last(5, signal)", name: kappa_steps_cartpole}
    - {type: sweep, metric: "steps_to(eval_return > -100)", param: temperature.kappa, log_x: true, where: {env: MountainCar-v0}, split: env.id, marker: "mean_last(5, signal)", name: kappa_steps_mountaincar}
