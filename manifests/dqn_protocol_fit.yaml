# Which DQN protocol fits the paper's Table 1 best? The paper states none of DQN's
# settings; dqn_protocol_factorial.yaml showed which of them move ERTS's final tau and the
# learning speed, for one strategy. This study is the search for all six strategies of Table 1:
# the six open settings of dqn_protocol_factorial.yaml in a full 2^6 (64 protocols) x Table 1's
# six strategies = 384 cells, on FIT SEEDS 100-102 only, kept apart from the seeds 0-9 that
# table1_cartpole_dqn_fitted.yaml reports.
#
# The criterion, fixed before the search ran (scripts/dqn-protocol-fit computes it from this
# study's tables/trials.csv): for a protocol p,
#   D(p) = 1/6 sum over the six strategies s of
#          ((median final tau(s) - paper tau(s)) / 1.9)^2
#        + ((median steps to > 200 (s) - paper steps(s)) / 10,000)^2
# medians over the fit seeds; a seed that never passes 200 counts as 10,500 (one evaluation
# period past the budget); 1.9 = tau_max - tau_min and 10,000 = the budget scale both terms to
# [0, 1]. The protocol with the smallest D is Table 1's fitted protocol. Peak reward is left out
# of D on purpose: it is the claim the fitted table then tests, not a target to fit.
#   make study MANIFEST=manifests/dqn_protocol_fit.yaml OUT=out/dqn-protocol-fit
#   scripts/dqn-protocol-fit out/dqn-protocol-fit
# Cost: 1,152 trials, about 22 min with 2 workers. Its ranking is in docs/results.md (no
# report folder of its own).
study: dqn-protocol-fit
title: "Table 1's six strategies over DQN's 2^6 open settings, fit seeds 100-102"
include: [table1_cartpole_dqn.yaml]
design:
  type: full_factorial
  factors:
    strategy:
      levels:
        "Fixed tau=0.1": {temperature: {type: fixed, tau: 0.1}}
        "Fixed tau=1.0": {temperature: {type: fixed, tau: 1.0}}
        "Anneal 2.0 -> 0.1": {temperature: {type: linear_anneal, tau_start: 2.0, tau_end: 0.1}}
        "VDBE-Softmax": {temperature: {type: vdbe_softmax, tau_min: 0.1, tau_max: 2.0}}
        "ERTS (kappa=0.5)": {temperature.kappa: 0.5}
        "ERTS (kappa=2.0)": {temperature.kappa: 2.0}
    loss:
      levels:
        huber: {agent.huber_delta: 1.0}
        squared: {agent.huber_delta: 1e6}
    agent.lr: [1e-3, 2.5e-4]
    agent.target_update: [500, 100]
    agent.learning_starts: [500, 1000]
    agent.train_freq: [1, 4]
    torso.width: [64, 128]
seeds: [100, 101, 102]
report:
  tables: []
  plots: []
