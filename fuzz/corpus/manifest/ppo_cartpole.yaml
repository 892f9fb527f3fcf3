# PPO on CartPole-v1 with the RL Baselines3 Zoo's hyperparameters for it (hyperparams/ppo.yml:
# n_envs 8, n_steps 32, batch 256, gae_lambda 0.8, gamma 0.98, n_epochs 20, lr 1e-3 annealed,
# ent_coef 0; the zoo also anneals clip 0.2 -> 0, which erts does not), 100,000 env steps.
# The learn check of tests/learn/ppo_learn_test.cpp runs this manifest: the median over 5
# seeds of the final rolling-10 training return must reach 450.
study: ppo-cartpole
title: "PPO on CartPole-v1 (RL Zoo hyperparameters, 100k env steps)"
base:
  env: {id: CartPole-v1}
  agent: {type: ppo, num_envs: 8, num_steps: 32, num_minibatches: 1, update_epochs: 20, lr: 1e-3}
  torso: {type: mlp, width: 64, depth: 2, activation: tanh}
  objective: {type: ppo_clip, clip: 0.2}
  advantage: {type: gae, gamma: 0.98, lambda: 0.8}
  budget: {env_steps: 100000}
design: {type: variants, variants: {"PPO (zoo)": {}}}
seeds: 5
eval: {every: 10000, episodes: 5, policy: greedy}
metrics: ["mean_last(10, return)", peak(eval_return), final(eval_return)]
report:
  tables:
    - rows: variant
      columns: ["mean_last(10, return)", peak(eval_return), final(eval_return)]
  plots: [learning_curve(return)]
