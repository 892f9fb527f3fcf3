# The six factors of Table 4 in a full 2^6 factorial: 64 cells x 3 seeds = 192
# trials of Table 4's protocol (400 episodes, max_episode_steps 2000; every setting pinned in
# table4_walker_ablation.yaml, included below). A leave-one-out design (Table 4) measures each
# component against the full stack only; the factorial also estimates every two-way
# interaction (does the LSTM matter only with prioritized replay? the entropy bonus only
# without per-state ERTS?). Its report, docs/walker-factorial/report.md, gives 10,741.0 s of
# trial wall time for the 192 trials, about 1.5 h on 2 workers: its own target, not in
# `make study`; resumable (rerun the same command), a case for the Slurm backend.
#   make study MANIFEST=manifests/walker_factorial.yaml OUT=out/walker-factorial
# or, after walker_half_fraction.yaml has run, only the other half (96 trials):
#   build/erts run manifests/walker_factorial.yaml --out out/walker-factorial --reuse out/walker-half-fraction
# Levels: the first listed is the full stack's ("on"), the second the Table 4 "off" level.
# "Small network" depends on the torso: the LSTM's 128 hidden units -> 32 (as Table 4), the
# MLP's 64 -> 16 (the same quarter), through a conditional override (study/manifest.hpp).
# Report: docs/walker-factorial/ (with the half fraction's estimates beside); docs/results.md.
study: walker-factorial
title: "Table 4's six factors, full 2^6 factorial, 400 episodes, {seeds} seeds"
include: [table4_walker_ablation.yaml]
design:
  type: full_factorial
  factors:
    ppo: {levels: {"on": null, "off": {objective: {type: vanilla_pg}}}}
    gae: {levels: {"on": null, "off": {advantage: {type: monte_carlo, gamma: 0.99}}}}
    lstm: {levels: {"on": null, "off": {torso: {type: mlp, width: 64, depth: 2, activation: tanh}}}}
    entropy: {levels: {"on": null, "off": {entropy: {type: none}}}}
    prioritized: {levels: {"on": null, "off": {replay: {type: none}}}}
    width:
      levels:
        "on": null
        "off": [{when: {torso.type: lstm}, set: {torso.hidden: 32}},
                {when: {torso.type: mlp}, set: {torso.width: 16}}]
seeds: 3
report:
  effects:
    metrics: ["mean_last(100, length)", "frac_last(100, finished >= 1)", "mean_last(100, return)",
              "best_rolling_mean(50, return)"]
    order: 2
    ci: auto
    interaction_plots: 2
    # The half fraction's cells are 32 of these 64 (F = ABCDE: the width factor is the +-1
    # product of the other five). Its analysis beside the whole design's, from the same trials
    # (run walker_half_fraction.yaml first and this with --reuse out/walker-half-fraction: the
    # 96 shared trials are copied, bit for bit what this study would compute, and only the
    # other 96 run).
    fractions:
      - {name: "half fraction 2^(6-1), I = ABCDEF", generators: {F: ABCDE}}
  tables:
    - name: cells
      title: "Table 4's factors, full factorial: every cell, {seeds} seeds"
      columns:
        - {metric: "mean_last(100, length)", label: "Mean length (last 100)"}
        - {metric: "frac_last(100, finished >= 1)", label: "Finished the course", digits: 2}
        - {metric: "mean_last(100, return)", label: "Mean return (last 100)"}
        - {metric: "best_rolling_mean(50, return)", label: "Best rolling-50 return"}
  plots: []
