# expect: 7:29: temperature erts.kappa = '-1': expected float in > 0
study: bad
base:
  env: {id: CartPole-v1}
  agent: {type: dqn, gamma: 0.99}
  torso: {type: mlp, width: 64, depth: 2}
  temperature: {type: erts, kappa: -1, tau_min: 0.1, tau_max: 2.0}
  replay: {type: uniform, capacity: 10000}
  budget: {env_steps: 1000}
design:
  type: variants
  variants:
    "kappa 1": {temperature.kappa: 1}
    "kappa 2": {temperature.kappa: 2}
seeds: 2
