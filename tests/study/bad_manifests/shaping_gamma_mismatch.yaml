# expect: 4:51: env MountainCar-v0.shaping_gamma (0.9) must equal agent dqn.gamma (0.99,
study: bad
base:
  env: {id: MountainCar-v0, reward_shaping: true, shaping_gamma: 0.9}
  agent: {type: dqn, gamma: 0.99}
  torso: {type: mlp, width: 64, depth: 2}
  replay: {type: uniform, capacity: 10000}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0}
  budget: {env_steps: 1000}
design:
  type: variants
  variants:
    "ERTS": {}
seeds: 2
