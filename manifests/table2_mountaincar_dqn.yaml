# The paper's Table 2: DQN on MountainCar-v0 with shaped reward, 15,000 env steps.
# The paper does not say which shaping it used; erts uses potential-based shaping
# r + gamma * Phi(s') - Phi(s), Phi(s) = scale * (0.5 v^2 + 0.0025 sin(3x) / 3) (the car's
# mechanical energy per unit mass), which leaves the optimal policy unchanged (Ng et al. 1999).
# Evaluation returns are the true (unshaped) returns, so "Steps to > -100" means the car
# reaches the flag in fewer than 100 steps on average.
# shaping_scale 100000: the paper gives no scale. With it, one step's shaping term is a few
# units (v changes by ~1e-3 per step: 1e5 * v dv ~ 7), so TD errors are O(1-5), the scale of
# the paper's kappa = 1 and 5. Measured with 2 seeds, 15,000 steps: scale 100 and 1000 never
# leave -200 (the shaping is drowned by the -1 per step), 20000 peaks at -130 to -200, 100000
# at -100 to -155, the paper's range.
#
# Cost: 60 trials; its report, docs/paper-run/table2-mountaincar-dqn/report.md, gives 95.7 s of
# trial wall time for them, about 50 s on 2 workers. Part of `make study`; alone:
#   build/erts run manifests/table2_mountaincar_dqn.yaml
# Report: docs/paper-run/table2-mountaincar-dqn/; docs/results.md.
study: table2-mountaincar-dqn
title: "MountainCar-v0 with shaped reward, DQN, 15,000 env steps (paper Table 2)"
include: [defaults/dqn.yaml]
base:
  env: {id: MountainCar-v0, reward_shaping: true, shaping_scale: 100000, shaping_gamma: 0.99}
  temperature: {type: erts, kappa: 1.0, tau_min: 0.2, tau_max: 3.0, window: 100}
  budget: {env_steps: 15000, wall_s: 900}
design:
  type: variants
  variants:
    "Fixed tau=0.5": {temperature: {type: fixed, tau: 0.5}}
    "Fixed tau=2.0": {temperature: {type: fixed, tau: 2.0}}
    "Anneal 3.0 -> 0.2": {temperature: {type: linear_anneal, tau_start: 3.0, tau_end: 0.2}}
    "VDBE-Softmax": {temperature: {type: vdbe_softmax, tau_min: 0.2, tau_max: 3.0}}
    "ERTS (kappa=1.0)": {temperature.kappa: 1.0}
    "ERTS (kappa=5.0)": {temperature.kappa: 5.0}
seeds: 10
eval: {every: 500, episodes: 10, policy: behaviour}
metrics:
  - peak(eval_return)
  - steps_to(eval_return > -100)
  - final(tau)
  - "mean_last(5, signal)"
report:
  baseline: VDBE-Softmax
  tables:
    - name: table2
      title: "MountainCar-v0 (shaped), DQN, 15,000 env steps (paper Table 2), {seeds} seeds"
      row_header: Strategy
      columns:
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: steps_to(eval_return > -100), label: Steps to > -100}
        - {metric: final(tau), label: Final tau, digits: 3}
      paper:
        "Fixed tau=0.5": {peak(eval_return): -75.8, steps_to(eval_return > -100): 7000, final(tau): 0.500}
        "Fixed tau=2.0": {peak(eval_return): -89.8, steps_to(eval_return > -100): 2500, final(tau): 2.000}
        "Anneal 3.0 -> 0.2": {peak(eval_return): -107.0, steps_to(eval_return > -100): never, final(tau): 0.293}
        "VDBE-Softmax": {peak(eval_return): -92.1, steps_to(eval_return > -100): 13000, final(tau): 0.608}
        "ERTS (kappa=1.0)": {peak(eval_return): -71.1, steps_to(eval_return > -100): 2000, final(tau): 0.838}
        "ERTS (kappa=5.0)": {peak(eval_return): -70.8, steps_to(eval_return > -100): 4000, final(tau): 0.503}
  plots:
    - learning_curve(eval_return)
    - {type: trace, curve: tau, beside: signal}
