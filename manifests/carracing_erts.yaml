# CarRacing-v3 from pixels (the paper's unfinished Section 6.4): PPO with the conv torso, a
# fixed temperature against per-state ERTS on the encoder's latent and a fixed-tau control at
# per-state ERTS's mean tau, 3 seeds.
# Cost: 9 trials x 250,000 agent steps, most of it the encoder's update (4 epochs of forward +
# backward). Its report, docs/carracing-erts/report.md, gives 6,097.0 s of trial wall time for
# the 9 trials (one of them counted from its last resume only), about 51 min on 2 workers.
# Not part of `make study`: its own run,
#   build/erts run manifests/carracing_erts.yaml --checkpoint-every 300
# resumable (rerun the same command). Report: docs/carracing-erts/ (docs/results.md).
#
# Renderer: render: fast (envs/box2d/car_racing_render.hpp) draws the frame from polygon
# coverage (0.16 ms a frame against 1.5 ms for Gymnasium's exact pixels; it differs at edges:
# 17.6% of the recorded frames' pixels, mean |difference| 0.26 a channel; exact inside uniform
# regions; docs/fidelity.md); `render: exact` gives Gymnasium's pixels at ~1.3 ms more a frame.
# The renderer is not neutral (manifests/carracing_render.yaml, docs/carracing-render/):
# compare temperatures within one renderer, and use exact for claims about Gymnasium's env.
# Trial ids name configurations, not renderers: a renderer change must be rerun into a new
# --out, or the old store's trials are taken as finished.
#
# Observation: the 96 x 96 x 3 frame shrunk as the RL Zoo does for CarRacing (64 x 64 by area,
# grayscale, 2 stacked frames; hyperparams/ppo.yml's CarRacing entry and the sb3/ppo_lstm-
# CarRacing-v0 card), with a frame skip of 2 (the Zoo's FrameSkip(2)): an agent step is 2 env
# frames, and budget.env_steps counts agent steps (500,000 env frames). What keeps it
# affordable on 2 cores, against the Zoo's 4M steps: 250,000 agent steps, 4 epochs (the Zoo 10),
# the Nature encoder at 64 x 64 (4.1M multiply-adds a frame forward; bench/conv_bench.cpp).
# PPO: the Zoo's 8 envs, n_steps 128 (the Zoo 512; a rollout of 1,024 samples), minibatches
# of 128 (the Zoo's batch_size), lr 1e-4 annealed linearly (the Zoo's lin_1e-4), gamma 0.99,
# GAE lambda 0.95, clip 0.2, no entropy bonus (ent_coef 0), reward normalisation only (the
# Zoo: norm_reward true, norm_obs false; the torso scales bytes by 1/255). Not the Zoo's: gSDE
# and log_std_init -2 (erts's Gaussian head has a state-independent log-std starting at 0,
# CleanRL's), GELU (the encoder uses ReLU, Nature DQN's), ortho_init false (orthogonal here).
#
# Per-state ERTS on pixels: the world model predicts the next latent (the encoder's 512
# features, stop-gradient) from the latent and the action, the uncertainty net reads the
# latent (components/agents/ppo_run.cpp); tau(s) in [0.3, 1.0], kappa 0.5: walker_tune.yaml's
# range (the one that moved the walker), not tuned here.
study: carracing-erts
title: "CarRacing-v3 from pixels: PPO + conv torso, fixed tau vs per-state ERTS, {seeds} seeds"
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
    "PPO, fixed tau = 1": {}
    "PPO + per-state ERTS on the latent, tau in [0.3, 1.0]":
      {temperature: {type: erts_per_state, tau_min: 0.3, tau_max: 1.0, kappa: 0.5},
       world_model: {type: dynamics, horizon: 5}, uncertainty: {type: state_uncertainty_net}}
    # The control for "less noise overall": the first run's per-state ERTS ended at a mean
    # tau(s) of 0.47 (this run's: 0.471), so a fixed tau there, without the state dependence.
    "PPO, fixed tau = 0.47 (control)": {temperature: {type: fixed, tau: 0.47}}
seeds: 3
eval: {every: 0}
metrics:
  - "mean_last(20, true_return)"
  - "best_rolling_mean(20, true_return)"
  - "peak(true_return)"
  - "mean(true_return)"
  - "final(tau_s_mean)"
report:
  tables:
    - name: carracing
      rows: variant
      columns:
        - {metric: "mean_last(20, true_return)", label: "Final rolling-20 return"}
        - {metric: "best_rolling_mean(20, true_return)", label: "Best rolling-20 return"}
        - {metric: "peak(true_return)", label: "Best episode"}
        - {metric: "mean(true_return)", label: "Mean return over training"}
        - {metric: "final(tau_s_mean)", label: "Final mean tau(s)", digits: 3}
  plots:
    - {type: learning_curve, curve: true_return, xlabel: "agent steps (2 frames each)"}
    - {type: learning_curve, curve: tau_s_mean, xlabel: "agent steps (2 frames each)",
       cells: ["PPO + per-state ERTS on the latent, tau in [0.3, 1.0]"]}
    - {type: learning_curve, curve: tau_s_std, xlabel: "agent steps (2 frames each)",
       cells: ["PPO + per-state ERTS on the latent, tau in [0.3, 1.0]"]}
