# An attempt to solve BipedalWalker-v3 (rolling-100 training return >= 300) within 5M env steps
# a seed, with and without per-state ERTS, using the RL Baselines3 Zoo's PPO hyperparameters
# for it (hyperparams/ppo.yml: n_envs 32, n_steps 2048, batch 64, gamma 0.999, gae_lambda
# 0.95, 10 epochs, lr 3e-4, clip 0.18, ent_coef 0, obs and reward normalisation), the
# standard 1,600-step limit. Four variants: the Zoo's PPO, with per-state ERTS in [0.5, 1.5],
# with the range walker_tune.yaml chose ([0.3, 1.0]), and its fixed-tau control.
# Cost: 4 x 5 seeds x 5M = 100M env steps, about 2 h on 2 workers of machine A (a trial on
# one core: 310-354 s without the world model and uncertainty net, 381 s with them; see
# docs/results.md). Not part of `make study` (resumable: `erts run` again continues each trial
# from its checkpoint):
#   build/erts run manifests/walker_solve.yaml --checkpoint-every 300
# Anchors: the paper never solved it (289.1 best rolling-50); the Zoo's benchmark reports PPO
# 287.9 at 5M steps (deterministic evaluation); CleanRL reports PPO 172 +- 96 at 8M (10 seeds).
# Report: docs/walker-solve/ (docs/results.md).
study: walker-solve
title: "BipedalWalker-v3 within 5M env steps: PPO (RL Zoo settings) with and without per-state ERTS"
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
    "PPO (Zoo)": {}
    "PPO (Zoo) + per-state ERTS":
      temperature: {type: erts_per_state, tau_min: 0.5, tau_max: 1.5, kappa: 0.5}
      world_model: {type: dynamics, horizon: 5}
      uncertainty: {type: state_uncertainty_net}
    # Chosen by manifests/walker_tune.yaml on seeds 100-101 (best rolling-100 286.8 there, the
    # [0.5, 1.5] range 259.6, PPO (Zoo) 258.6): a lower tau range. Its control is a fixed tau
    # at the tuned runs' mean tau(s) over training (0.547 and 0.536 on seeds 100-101), so a gain
    # of the per-state temperature is told apart from a gain of less noise overall.
    "PPO (Zoo) + per-state ERTS [0.3, 1.0] (tuned)":
      temperature: {type: erts_per_state, tau_min: 0.3, tau_max: 1.0, kappa: 0.5}
      world_model: {type: dynamics, horizon: 5}
      uncertainty: {type: state_uncertainty_net}
    "PPO (Zoo), fixed tau 0.54 (its control)":
      temperature: {type: fixed, tau: 0.54}
seeds: 5
eval: {every: 250000, episodes: 10, policy: greedy}
metrics:
  - "best_rolling_mean(100, return)"
  - "best_rolling_mean(50, return)"
  - "mean_last(100, return)"
  - peak(eval_return)
  - "steps_to(eval_return >= 300)"
report:
  tables:
    - name: walker_solve
      rows: variant
      columns:
        - {metric: "best_rolling_mean(100, return)", label: "Best rolling-100 return"}
        - {metric: "best_rolling_mean(50, return)", label: "Best rolling-50 return"}
        - {metric: "mean_last(100, return)", label: "Final rolling-100 return"}
        - {metric: peak(eval_return), label: "Peak greedy eval return"}
  plots:
    - {type: learning_curve, curve: return, xlabel: env steps}
    - {type: learning_curve, curve: eval_return, xlabel: env steps}
