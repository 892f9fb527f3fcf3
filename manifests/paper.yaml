# Every table of the paper erts can run so far: `make study` runs this suite.
# Tables 1 and 2 (DQN) and Table 3 (GRPO); Table 4 (the PPO + LSTM + per-state ERTS ablation on
# BipedalWalker-v3) arrives with the PPO stack.
suite: paper
title: "Error-Rate Temperature Steering: the paper's Tables 1-3, regenerated over seeds"
studies:
  - table1_cartpole_dqn.yaml
  - table2_mountaincar_dqn.yaml
  - table3_grpo.yaml
