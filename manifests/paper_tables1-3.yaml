# The paper's Tables 1-3 alone (DQN and GRPO), in minutes on 2 cores:
# `make study MANIFEST=manifests/paper_tables1-3.yaml`, into out/paper (the folders `make study`
# uses, so a later `make study` keeps these trials and runs Table 4 alone).
# Cost: 220 trials; the reports under docs/paper-run/ give 398.4 s of trial wall time for them
# (Table 1 59.0 s, Table 2 95.7 s, Table 3 243.7 s), about 3 min 20 s on 2 workers.
# Report: docs/paper-run/; docs/results.md.
suite: paper
title: "Error-Rate Temperature Steering: the paper's Tables 1-3, regenerated over seeds"
studies:
  - table1_cartpole_dqn.yaml
  - table2_mountaincar_dqn.yaml
  - table3_grpo.yaml
