# Every table of the paper: `make study` runs this suite into out/paper.
# Tables 1 and 2 (DQN), Table 3 (GRPO) and Table 4 (the PPO + LSTM + per-state ERTS ablation on
# BipedalWalker-v3). Tables 1-3 take minutes on 2 cores; Table 4 (35 walker trials of 400
# episodes) about an hour on 2 cores (one seed measured: 23.6 min on one core). Tables 1-3 alone:
# `make study MANIFEST=manifests/paper_tables1-3.yaml`.
# Reports: docs/paper-run/ (Tables 1-3) and docs/table4/ (Table 4); docs/results.md.
suite: paper
title: "Error-Rate Temperature Steering: the paper's Tables 1-4, regenerated over seeds"
studies:
  - table1_cartpole_dqn.yaml
  - table2_mountaincar_dqn.yaml
  - table3_grpo.yaml
  - table4_walker_ablation.yaml
