# expect: 1:1: the manifest needs 'design:'
study: bad
base:
  env: {id: CartPole-v1}
  agent: {type: dqn, gamma: 0.99}
  torso: {type: mlp, width: 64, depth: 2}
  replay: {type: uniform, capacity: 10000}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0}
  budget: {env_steps: 1000}
seeds: 2
