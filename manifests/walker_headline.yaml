# The paper's long run (Section 6): the full per-state ERTS stack of Table 4 on
# BipedalWalker-v3 (2,000-step cap) for 20,000 episodes, 3 seeds. The paper's best 50-episode
# rolling mean was 289.1 (never solved).
# Cost: 20.6-27.6M env steps a seed for the 20,000 episodes (the budget caps it at 40M). Its
# report, docs/walker-headline/report.md, gives 7,670.6 s of trial wall time for the 3 trials
# (seeds 0 and 1 counted from their resume at 15.8M and 15.4M env steps: a lower bound), so at
# least about 1 h 5 min on 2 workers. Not part of `make study`; each trial checkpoints
# (latest.ckpt every 5 minutes, best.ckpt by rolling-50 return) and resumes when the command is
# run again:
#   build/erts run manifests/walker_headline.yaml --checkpoint-every 300
# Report: docs/walker-headline/ (docs/results.md).
study: walker-headline
title: "The per-state ERTS stack on BipedalWalker-v3, 20,000 episodes, {seeds} seeds"
base:
  env: {id: BipedalWalker-v3, max_episode_steps: 2000}
  agent: {type: ppo, num_envs: 8, num_steps: 256, num_minibatches: 4, update_epochs: 10,
          lr: 3e-4, max_episodes: 20000}
  torso: {type: lstm, hidden: 128}
  objective: {type: ppo_clip, clip: 0.2, clip_value: true}
  advantage: {type: gae, gamma: 0.99, lambda: 0.95}
  entropy: {type: tau_coupled, coef: 0.01}
  replay: {type: prioritized, alpha: 0.6, beta0: 0.4}
  normalize: {type: running}
  temperature: {type: erts_per_state, tau_min: 0.5, tau_max: 1.5, kappa: 0.5}
  world_model: {type: dynamics, horizon: 5}
  uncertainty: {type: state_uncertainty_net}
  budget: {env_steps: 40000000}
design: {type: variants, variants: {"Full stack": {}}}
seeds: 3
eval: {every: 0}
metrics:
  - "best_rolling_mean(50, return)"
  - "episodes_to_best_rolling_mean(50, return)"
  - "steps_to_best_rolling_mean(50, return)"
  - "mean_last(50, return)"
  # how long a seed stayed near its best: episodes whose rolling-50 mean was at least 260,
  # within 10% of the paper's best 289.1
  - "count_rolling_mean(50, return >= 260)"
  - "best_rolling_mean(100, return)"
  - "count_rolling_mean(100, return >= 300)"
  - "mean_last(100, return)"
  - "count(return >= 300)"
report:
  tables:
    - name: walker_headline
      rows: variant
      columns:
        - {metric: "best_rolling_mean(50, return)", label: "Best rolling-50 return"}
        - {metric: "episodes_to_best_rolling_mean(50, return)", label: "first reached at episode"}
        - {metric: "steps_to_best_rolling_mean(50, return)", label: "at env step"}
        - {metric: "mean_last(50, return)", label: "Final rolling-50 return"}
        - {metric: "count_rolling_mean(50, return >= 260)", label: "episodes with rolling-50 >= 260"}
        - {metric: "best_rolling_mean(100, return)", label: "Best rolling-100 return (solved: >= 300)"}
        - {metric: "count_rolling_mean(100, return >= 300)", label: "episodes solved (rolling-100 >= 300)"}
      paper:
        "Full stack": {"best_rolling_mean(50, return)": 289.1,
                       "episodes_to_best_rolling_mean(50, return)": 12300,
                       "mean_last(50, return)": 200.5}
  plots:
    - {type: learning_curve, curve: return, x: episodes, name: learning_curve_return_episodes}
    - {type: learning_curve, curve: return, xlabel: env steps}
