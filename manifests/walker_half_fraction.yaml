# Table 4's six factors in a 2^(6-1) half fraction: F = ABCDE (F = width, the
# sixth listed factor), defining relation I = ABCDEF, resolution VI: main effects are aliased
# with five-factor interactions and two-way interactions with four-factor ones, so every main
# effect and two-way interaction is estimable from 32 cells x 3 seeds = 96 trials, half of
# walker_factorial.yaml's 192 (`erts explain` prints the alias chains). Same protocol and
# levels as walker_factorial.yaml (see there). Its report, docs/walker-half-fraction/report.md,
# gives 5,450.9 s of trial wall time for the 96 trials, about 45 min on 2 workers. Its own
# target:
#   make study MANIFEST=manifests/walker_half_fraction.yaml OUT=out/walker-half-fraction
# Once both have run, their effects tables side by side show what the half fraction gives up.
# Report: docs/walker-half-fraction/; docs/results.md.
study: walker-half-fraction
title: "Table 4's six factors, half fraction 2^(6-1) (I = ABCDEF, resolution VI), {seeds} seeds"
include: [table4_walker_ablation.yaml]
design:
  type: fractional_factorial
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
  generators: {F: ABCDE}
seeds: 3
report:
  effects:
    metrics: ["mean_last(100, length)", "frac_last(100, finished >= 1)", "mean_last(100, return)",
              "best_rolling_mean(50, return)"]
    order: 2
    ci: auto
    interaction_plots: 2
  tables:
    - name: cells
      title: "Table 4's factors, half fraction: every cell, {seeds} seeds"
      columns:
        - {metric: "mean_last(100, length)", label: "Mean length (last 100)"}
        - {metric: "frac_last(100, finished >= 1)", label: "Finished the course", digits: 2}
        - {metric: "mean_last(100, return)", label: "Mean return (last 100)"}
        - {metric: "best_rolling_mean(50, return)", label: "Best rolling-50 return"}
  plots: []
