# Every table of the paper: `make study` runs this suite into out/paper.
# Tables 1 and 2 (DQN), Table 3 (GRPO) and Table 4 (the PPO + LSTM + per-state ERTS ablation on
# BipedalWalker-v3). Tables 1-3 take minutes on 2 workers (docs/paper-run/: 398.4 s of trial
# wall time for their 220 trials, about 3 min 20 s); Table 4 (35 walker trials of 400 episodes;
# docs/table4/report.md: 4,252.6 s of trial wall time) about 35 min. Tables 1-3 alone:
# `make study MANIFEST=manifests/paper_tables1-3.yaml`.
# Reports: docs/paper-run/ (Tables 1-3) and docs/table4/ (Table 4); docs/results.md.
suite: paper
title: "Error-Rate Temperature Steering: the paper's Tables 1-4, regenerated over seeds"
studies:
  - table1_cartpole_dqn.yaml
  - table2_mountaincar_dqn.yaml
  - table3_grpo.yaml
  - table4_walker_ablation.yaml
