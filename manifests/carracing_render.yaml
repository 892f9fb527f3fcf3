# Does the renderer change what the agent learns? manifests/carracing_erts.yaml trains on
# `render: fast` (coverage rasteriser: 0.16 ms a frame; 17.6% of the pixels of Gymnasium's
# recorded frames differ, mean |difference| 0.26 a channel, uniform regions exact), not on
# `render: exact` (Gymnasium's pixels, all 30 recorded frames equal, ~1.5 ms a frame). This runs
# carracing_erts.yaml's fixed tau = 1 cell on both, 3 seeds: the fast cell's configuration is
# that manifest's, so its trials have the same ids and must reproduce the digests of
# docs/carracing-erts/; the exact cell is the same agent on Gymnasium's frames.
# Cost: 6 trials x 250,000 agent steps. Its report, docs/carracing-render/report.md, gives
# 5,279.8 s of trial wall time for the 6 trials, 46 min 37 s on 2 workers (a fast trial
# 459-604 s there, an exact one 1,187-1,296 s). Not part of `make study`:
#   build/erts run manifests/carracing_render.yaml --checkpoint-every 300
# resumable. Report: docs/carracing-render/ (docs/results.md).
study: carracing-render
title: "CarRacing-v3: PPO + conv torso (fixed tau = 1) on render fast vs exact, {seeds} seeds"
base:
  env: {id: CarRacing-v3, render: fast, frame_skip: 2, grayscale: true, resize: 64, frame_stack: 2}
  agent: {type: ppo, num_envs: 8, num_steps: 128, num_minibatches: 8, update_epochs: 4,
          lr: 1e-4, max_grad_norm: 0.5}
  torso: {type: conv, features: 512}
  objective: {type: ppo_clip, clip: 0.2}
  advantage: {type: gae, gamma: 0.99, lambda: 0.95}
  normalize: {type: running, obs: false, reward: true}
  budget: {env_steps: 250000}
design:
  type: variants
  variants:
    # The slow cell first, so that the two workers finish together.
    "render: exact (Gymnasium's pixels)": {env: {render: exact}}
    "render: fast (carracing_erts.yaml's)": {}
seeds: 3
eval: {every: 0}
metrics:
  - "mean_last(20, true_return)"
  - "best_rolling_mean(20, true_return)"
  - "peak(true_return)"
  - "mean(true_return)"
report:
  tables:
    - name: carracing_render
      rows: variant
      columns:
        - {metric: "mean_last(20, true_return)", label: "Final rolling-20 return"}
        - {metric: "best_rolling_mean(20, true_return)", label: "Best rolling-20 return"}
        - {metric: "peak(true_return)", label: "Best episode"}
        - {metric: "mean(true_return)", label: "Mean return over training"}
  plots:
    - {type: learning_curve, curve: true_return, xlabel: "agent steps (2 frames each)"}
