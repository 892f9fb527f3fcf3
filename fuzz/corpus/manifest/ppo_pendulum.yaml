# Continuous PPO on Pendulum-v1: the RL Baselines3 Zoo's PPO hyperparameters for Pendulum-v1
# (hyperparams/ppo.yml: n_envs 4, lr 1e-3, n_epochs 10, gae_lambda 0.95, clip 0.2, ent_coef 0),
# with three changes: no gSDE (erts's Gaussian head has a state-independent log-std, CleanRL's),
# gamma 0.99 (measured better than the zoo's 0.9 without gSDE), n_steps 512 with 32
# minibatches of 64, and observation + reward normalisation. 200,000 env steps.
# The learn check of tests/learn/ppo_learn_test.cpp runs this manifest.
study: ppo-pendulum
title: "PPO on Pendulum-v1 (continuous actions, 200k env steps)"
base:
  env: {id: Pendulum-v1}
  agent: {type: ppo, num_envs: 4, num_steps: 512, num_minibatches: 32, update_epochs: 10, lr: 1e-3}
  torso: {type: mlp, width: 64, depth: 2, activation: tanh}
  advantage: {type: gae, gamma: 0.99, lambda: 0.95}
  normalize: {type: running}
  budget: {env_steps: 200000}
design: {type: variants, variants: {"PPO (zoo, no gSDE)": {}}}
seeds: 5
eval: {every: 20000, episodes: 5, policy: greedy}
metrics: ["mean_last(10, return)", peak(eval_return), final(eval_return)]
report:
  tables:
    - rows: variant
      columns: ["mean_last(10, return)", peak(eval_return), final(eval_return)]
  plots: [learning_curve(return)]
