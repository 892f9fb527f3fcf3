# The paper's Table 1 at the DQN protocol that fits it best: the same six strategies,
# budget and evaluation as table1_cartpole_dqn.yaml (included; its defaults stay the committed
# Table 1), with the protocol that manifests/dqn_protocol_fit.yaml's search ranked first by the
# criterion stated there, on fit seeds 100-102 (`scripts/dqn-protocol-fit out/dqn-protocol-fit`:
# D = 0.0274 of 64 protocols; the defaults' protocol: D = 0.545, 56th). Reported here on seeds
# 0-9, which the fit never saw. The protocol: squared TD loss (CleanRL), Adam lr 2.5e-4
# (CleanRL), hard target update every 100 steps, 1,000 random steps first, one update per step,
# two hidden layers of 128.
# Cost: 60 trials; its report, docs/table1-fitted/report.md, gives 111.1 s of trial wall time
# for them, about 1 min on 2 workers:
#   make study MANIFEST=manifests/table1_cartpole_dqn_fitted.yaml
# Report: docs/table1-fitted/; docs/results.md.
study: table1-cartpole-dqn-fitted
title: "CartPole-v1, DQN, 10,000 env steps (paper Table 1) at the fitted protocol"
include: [table1_cartpole_dqn.yaml]
base:
  agent: {huber_delta: 1e6, lr: 2.5e-4, target_update: 100, learning_starts: 1000, train_freq: 1}
  torso: {width: 128}
seeds: 10
report:
  tables:
    - name: table1
      title: "CartPole-v1, DQN, 10,000 env steps (paper Table 1) at the fitted protocol, {seeds} seeds"
      row_header: Strategy
      columns:
        - {metric: peak(eval_return), label: Peak reward}
        - {metric: steps_to(eval_return > 200), label: Steps to > 200}
        - {metric: count(eval_return >= 500), label: "Evals at 500", digits: 1}
        - {metric: final(tau), label: Final tau, digits: 3}
      paper:
        "Fixed tau=0.1": {peak(eval_return): 289.2, steps_to(eval_return > 200): 7000, final(tau): 0.100}
        "Fixed tau=1.0": {peak(eval_return): 500.0, steps_to(eval_return > 200): 2000, final(tau): 1.000}
        "Anneal 2.0 -> 0.1": {peak(eval_return): 403.4, steps_to(eval_return > 200): 4500, final(tau): 0.195}
        "VDBE-Softmax": {peak(eval_return): 484.9, steps_to(eval_return > 200): 2500, final(tau): 1.437}
        "ERTS (kappa=0.5)": {peak(eval_return): 394.0, steps_to(eval_return > 200): 4000, final(tau): 1.378}
        "ERTS (kappa=2.0)": {peak(eval_return): 500.0, count(eval_return >= 500): 3, steps_to(eval_return > 200): 3000, final(tau): 0.727}
