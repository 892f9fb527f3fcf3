# The tuning search behind walker_solve.yaml's "tuned" variants: RL Zoo PPO settings for
# BipedalWalker-v3 (as walker_solve.yaml) and five changes to them, each on seeds 100 and 101,
# seeds apart from the 0-4 that walker_solve.yaml reports (a configuration chosen on the
# reported seeds would flatter them). 5M env steps a trial, the standard 1,600-step limit;
# 12 trials. Its report, docs/walker-tune/report.md (AVX2 kernels: machine B of
# docs/performance.md), holds 10 of them: 10,262.1 s of trial wall time, about 1 h 25 min on 2
# workers. The changes: the Zoo's constant lr (CleanRL, and so erts,
# anneals it); 8 envs instead of 32 (4x as many updates in the same 5M steps, same 64-sample
# minibatches); per-state ERTS as walker_solve.yaml has it; a lower tau range [0.3, 1.0] (a
# narrower policy at states the world model knows, which is where the training return is lost
# to noise: the greedy evaluation scores ~30 above it); and both.
# Not part of `make study`; resumable:
#   build/erts run manifests/walker_tune.yaml --checkpoint-every 300
# Report: docs/walker-tune/, 10 of the 12 trials (not the cell "Zoo + ERTS [0.3, 1.0], 8 envs",
# which the same command runs); docs/results.md.
study: walker-tune
title: "BipedalWalker-v3 tuning search (seeds 100-101, 5M env steps)"
base:
  env: {id: BipedalWalker-v3}
  agent: {type: ppo, num_envs: 32, num_steps: 2048, num_minibatches: 1024, update_epochs: 10,
          lr: 3e-4}
  torso: {type: mlp, width: 64, depth: 2, activation: tanh}
  objective: {type: ppo_clip, clip: 0.18}
  advantage: {type: gae, gamma: 0.999, lambda: 0.95}
  normalize: {type: running}
  budget: {env_steps: 5000000}
design:
  type: variants
  variants:
    "Zoo": {}
    "Zoo, constant lr":
      agent: {anneal_lr: false}
    "Zoo, 8 envs":
      agent: {num_envs: 8, num_minibatches: 256}
    "Zoo + ERTS [0.5, 1.5]":
      temperature: {type: erts_per_state, tau_min: 0.5, tau_max: 1.5, kappa: 0.5}
      world_model: {type: dynamics, horizon: 5}
      uncertainty: {type: state_uncertainty_net}
    "Zoo + ERTS [0.3, 1.0]":
      temperature: {type: erts_per_state, tau_min: 0.3, tau_max: 1.0, kappa: 0.5}
      world_model: {type: dynamics, horizon: 5}
      uncertainty: {type: state_uncertainty_net}
    "Zoo + ERTS [0.3, 1.0], 8 envs":
      agent: {num_envs: 8, num_minibatches: 256}
      temperature: {type: erts_per_state, tau_min: 0.3, tau_max: 1.0, kappa: 0.5}
      world_model: {type: dynamics, horizon: 5}
      uncertainty: {type: state_uncertainty_net}
seeds: [100, 101]
eval: {every: 250000, episodes: 10, policy: greedy}
metrics:
  - "best_rolling_mean(100, return)"
  - "best_rolling_mean(50, return)"
  - "mean_last(100, return)"
  - peak(eval_return)
report:
  tables:
    - name: walker_tune
      rows: variant
      columns:
        - {metric: "best_rolling_mean(100, return)", label: "Best rolling-100 return"}
        - {metric: "best_rolling_mean(50, return)", label: "Best rolling-50 return"}
        - {metric: "mean_last(100, return)", label: "Final rolling-100 return"}
        - {metric: peak(eval_return), label: "Peak greedy eval return"}
  plots:
    - {type: learning_curve, curve: return, xlabel: env steps}
