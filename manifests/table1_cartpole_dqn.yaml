# The paper's Table 1: DQN on CartPole-v1, 10,000 env steps, six temperature strategies.
# The paper ran one seed; erts runs 10 and reports mean, 95% bootstrap CI, median and IQM.
#
# Peak reward = the best evaluation mean (10 episodes every 500 env steps, behaviour policy:
# softmax(Q / tau) at the current tau); Steps to > 200 = the first evaluation point whose mean
# exceeds 200; "(3 times)" = count of evaluation points at 500. Final tau = tau at the end.
# The anneal runs over the budget counted from learning_starts: progress (t - 500) / 10,000,
# so it ends at 2.0 - 1.9 * 0.95 = 0.195, as the paper prints.
#
# Cost: 60 trials; its report, docs/paper-run/table1-cartpole-dqn/report.md, gives 59.0 s of
# trial wall time for them, about 30 s on 2 workers. Part of `make study`; alone:
#   build/erts run manifests/table1_cartpole_dqn.yaml
# Report: docs/paper-run/table1-cartpole-dqn/; docs/results.md.
study: table1-cartpole-dqn
title: "CartPole-v1, DQN, 10,000 env steps (paper Table 1)"
include: [defaults/dqn.yaml]
base:
  env: {id: CartPole-v1}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0, window: 100}
  budget: {env_steps: 10000, wall_s: 900}
design:
  type: variants
  variants:
    "Fixed tau=0.1": {temperature: {type: fixed, tau: 0.1}}
    "Fixed tau=1.0": {temperature: {type: fixed, tau: 1.0}}
    "Anneal 2.0 -> 0.1": {temperature: {type: linear_anneal, tau_start: 2.0, tau_end: 0.1}}
    "VDBE-Softmax": {temperature: {type: vdbe_softmax, tau_min: 0.1, tau_max: 2.0}}
    "ERTS (kappa=0.5)": {temperature.kappa: 0.5}
    "ERTS (kappa=2.0)": {temperature.kappa: 2.0}
seeds: 10
eval: {every: 500, episodes: 10, policy: behaviour}
metrics:
  - peak(eval_return)
  - steps_to(eval_return > 200)
  - count(eval_return >= 500)
  - final(tau)
  - "mean_last(5, signal)"
report:
  baseline: VDBE-Softmax
  tables:
    - name: table1
      title: "CartPole-v1, DQN, 10,000 env steps (paper Table 1), {seeds} seeds"
      row_header: Strategy
      columns:
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: steps_to(eval_return > 200), label: Steps to > 200}
        - {metric: count(eval_return >= 500), label: "Evals at 500", digits: 1}
        - {metric: final(tau), label: Final tau, digits: 3}
      paper:
        "Fixed tau=0.1": {peak(eval_return): 289.2, steps_to(eval_return > 200): 7000, final(tau): 0.100}
        "Fixed tau=1.0": {peak(eval_return): 500.0, steps_to(eval_return > 200): 2000, final(tau): 1.000}
        "Anneal 2.0 -> 0.1": {peak(eval_return): 403.4, steps_to(eval_return > 200): 4500, final(tau): 0.195}
        "VDBE-Softmax": {peak(eval_return): 484.9, steps_to(eval_return > 200): 2500, final(tau): 1.437}
        "ERTS (kappa=0.5)": {peak(eval_return): 394.0, steps_to(eval_return > 200): 4000, final(tau): 1.378}
        "ERTS (kappa=2.0)": {peak(eval_return): 500.0, count(eval_return >= 500): 3, steps_to(eval_return > 200): 3000, final(tau): 0.727}
  plots:
    - learning_curve(eval_return)
    - {type: trace, curve: tau, beside: signal}
