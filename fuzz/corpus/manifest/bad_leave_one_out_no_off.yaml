# expect: 13:13: leave_one_out factor 'replay': expected {off: override}
study: bad
base:
  env: {id: CartPole-v1}
  agent: {type: dqn, gamma: 0.99}
  torso: {type: mlp, width: 64, depth: 2}
  replay: {type: uniform, capacity: 10000}
  temperature: {type: erts, kappa: 2.0, tau_min: 0.1, tau_max: 2.0}
  budget: {env_steps: 1000}
design:
  type: leave_one_out
  factors:
    replay: {of: {replay.capacity: 1}}
seeds: 2
