# The paper's Table 4: the leave-one-out ablation of the per-state ERTS stack on
# BipedalWalker-v3 (max_episode_steps 2000, as the paper's "2,000-step maximum"), 400 training
# episodes per trial, 5 seeds (the paper: one run per configuration).
#
# Every setting the paper leaves open is pinned here, with where it comes from:
#   ppo               CleanRL ppo_continuous_action.py (lr 3e-4 annealed, 10 epochs, gamma
#                     0.99, lambda 0.95, clip 0.2 with value clipping, Adam eps 1e-5, grad
#                     clip 0.5), with 8 envs x 256 steps and 4 minibatches of 2 env rollouts
#                     (an LSTM minibatch is whole env rollouts; CleanRL's ppo_atari_lstm uses
#                     8 envs and 4 minibatches); the episode budget ends a trial at the first
#                     iteration boundary after 400 episodes; 800,000 env steps (400 x 2,000)
#                     is the cap.
#   normalize         obs and reward, as CleanRL's continuous PPO (in every cell: not a factor).
#   torso             lstm, 128 hidden (CleanRL ppo_atari_lstm.py); "Small network": 32 hidden
#                     (the paper says only "reduced hidden size").
#   entropy           tau_coupled, coefficient 0.01 (CleanRL ppo.py's ent_coef; the
#                     continuous script's 0 would make "No entropy bonus" a no-op).
#   replay            prioritized over the current rollout (K = 1: replay_rollouts), alpha 0.6,
#                     beta 0.4 -> 1 (Schaul et al. 2016, proportional).
#   temperature       erts_per_state, tau in [0.5, 1.5] around the unscaled std (tau scales
#                     the Gaussian's std; the paper's DQN range [0.1, 2.0] would make the
#                     policy nearly deterministic at 0.1), kappa 0.5: the chained 5-step error
#                     (normalised units) measured over the first 60 episodes of every cell
#                     (seed 0) starts at 0.85 and falls to 0.40-0.46, so kappa 0.5 puts tau
#                     near the middle of its range and lets it follow the error down.
#   world_model       dynamics, H = 5 (the paper), its own prioritisation by its one-step error
#                     (on in every cell, so "No prioritized replay" removes the policy's replay
#                     only); the chained error is cut at episode ends (components/world_model).
#   uncertainty       state_uncertainty_net defaults.
#
# Cost: 35 trials, 20.0M env steps; its report, docs/table4/report.md, gives 4,252.6 s of trial
# wall time for them, about 35 min on 2 workers. Part of `make study`; alone
# (resumable from each trial's checkpoint):
#   build/erts run manifests/table4_walker_ablation.yaml
# Report: docs/table4/; docs/results.md.
study: table4-walker-ablation
title: "Per-state ERTS stack on BipedalWalker-v3 (Table 4): leave-one-out, 400 episodes, {seeds} seeds"
base:
  env: {id: BipedalWalker-v3, max_episode_steps: 2000}
  agent: {type: ppo, num_envs: 8, num_steps: 256, num_minibatches: 4, update_epochs: 10,
          lr: 3e-4, max_episodes: 400}
  torso: {type: lstm, hidden: 128}
  objective: {type: ppo_clip, clip: 0.2, clip_value: true}
  advantage: {type: gae, gamma: 0.99, lambda: 0.95}
  entropy: {type: tau_coupled, coef: 0.01}
  replay: {type: prioritized, alpha: 0.6, beta0: 0.4}
  normalize: {type: running}
  temperature: {type: erts_per_state, tau_min: 0.5, tau_max: 1.5, kappa: 0.5}
  world_model: {type: dynamics, horizon: 5}
  uncertainty: {type: state_uncertainty_net}
  budget: {env_steps: 800000}
design:
  type: leave_one_out
  factors:
    ppo: {off: {objective: {type: vanilla_pg}}}
    gae: {off: {advantage: {type: monte_carlo, gamma: 0.99}}}
    lstm: {off: {torso: {type: mlp, width: 64, depth: 2, activation: tanh}}}
    entropy: {off: {entropy: {type: none}}}
    prioritized: {off: {replay: {type: none}}}
    width: {off: {torso.hidden: 32}}
seeds: 5
eval: {every: 0}
metrics:
  - mean(length)
  - "mean_last(100, length)"
  - "frac_last(100, length >= 2000)"
  - "frac_last(100, truncated >= 1)"
  - "frac_last(100, finished >= 1)"
  - "mean_last(100, return)"
  - "best_rolling_mean(50, return)"
  - final(tau)
report:
  tables:
    - name: table4
      title: "Table 4: leave-one-out ablation, 400 episodes per trial, {seeds} seeds"
      rows: variant
      row_header: Configuration
      baseline: full
      columns:
        - {metric: mean(length), label: "Mean length (all)"}
        - {metric: "mean_last(100, length)", label: "Mean length (last 100)"}
        # No direction: a walker at the cap neither fell nor finished (docs/table4).
        - {metric: "frac_last(100, length >= 2000)", label: "Fraction at cap (last 100)", digits: 2,
           better: none}
      paper:
        full: {mean(length): 1308.9, "mean_last(100, length)": 2000.0, "frac_last(100, length >= 2000)": 1.00}
        ppo=off: {mean(length): 587.6, "mean_last(100, length)": 314.1, "frac_last(100, length >= 2000)": 0.12}
        gae=off: {mean(length): 540.5, "mean_last(100, length)": 1085.5, "frac_last(100, length >= 2000)": 0.52}
        lstm=off: {mean(length): 1385.1, "mean_last(100, length)": 1038.9, "frac_last(100, length >= 2000)": 0.35}
        entropy=off: {mean(length): 1539.6, "mean_last(100, length)": 1886.1, "frac_last(100, length >= 2000)": 0.94}
        prioritized=off: {mean(length): 1061.9, "mean_last(100, length)": 510.9, "frac_last(100, length >= 2000)": 0.21}
        width=off: {mean(length): 888.8, "mean_last(100, length)": 571.1, "frac_last(100, length >= 2000)": 0.24}
    - name: table4_outcomes
      title: "How the last 100 episodes ended (what 'at cap' cannot show), return and final tau"
      rows: variant
      row_header: Configuration
      columns:
        - {metric: "frac_last(100, truncated >= 1)", label: "Truncated at cap", digits: 2, better: none}
        - {metric: "frac_last(100, finished >= 1)", label: "Finished the course", digits: 2}
        - {metric: "mean_last(100, return)", label: "Mean return (last 100)"}
        - {metric: "best_rolling_mean(50, return)", label: "Best rolling-50 return"}
        - {metric: final(tau), label: "Final mean tau", digits: 3}
  plots:
    - {type: learning_curve, curve: return, xlabel: env steps}
    - {type: learning_curve, curve: length, xlabel: env steps}
