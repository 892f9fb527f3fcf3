# CI smoke study for ppo: one short trial per path through the agent, about a second in all.
# ctest runs it and compares its digests with tests/golden/smoke_ppo_digests.json
# (scripts/update-goldens rewrites them on purpose), so a change that moves any ppo path's
# numbers fails CI:
#   discrete mlp (CartPole), continuous mlp with running normalisation and a fixed entropy
#   bonus (Pendulum), the paper's per-state stack in miniature (lstm, prioritized rollout
#   units over 2 rollouts, per-state ERTS with its world model and uncertainty net, the
#   tau-coupled entropy bonus), a scalar ERTS on the advantage signal with Monte Carlo returns
#   and the target_kl stop, and the conv torso on CarRacing-v3's pixels.
study: smoke-ppo
title: "Smoke: every ppo path"
base:
  agent: {type: ppo, num_envs: 2, num_steps: 64, num_minibatches: 4, update_epochs: 2}
  budget: {env_steps: 512}
design:
  type: variants
  variants:
    "mlp CartPole": {env: {id: CartPole-v1}}
    "mlp Pendulum normalize":
      {env: {id: Pendulum-v1}, normalize: {type: running}, entropy: {type: fixed, coef: 0.01}}
    "lstm prioritized per-state ERTS":
      {env: {id: Pendulum-v1}, agent.replay_rollouts: 2, agent.num_minibatches: 2,
       torso: {type: lstm, hidden: 16}, replay: {type: prioritized},
       temperature: {type: erts_per_state, tau_min: 0.5, tau_max: 1.5, kappa: 0.5},
       world_model: {type: dynamics, width: 16}, uncertainty: {type: state_uncertainty_net, width: 16},
       entropy: {type: tau_coupled}}
    "erts advantage monte_carlo target_kl":
      {env: {id: CartPole-v1}, agent.target_kl: 0.005, advantage: {type: monte_carlo},
       temperature: {type: erts, signal: mean_abs_advantage, kappa: 1.0}}
    "conv CarRacing":
      {env: {id: CarRacing-v3}, torso: {type: conv, features: 32}, budget.env_steps: 128}
seeds: 1
eval: {every: 256, episodes: 1}
metrics: [mean(return)]
