# DQN defaults for the paper's Tables 1-2 (include: [defaults/dqn.yaml]).
#
# The paper gives none of these values: it says only that every method shares "identical
# network architecture, replay buffer, batch size, optimizer, and random seed". Each comment
# below says which standard implementation a value follows (CleanRL's dqn.py,
# Stable-Baselines3's DQN, or PyTorch's own defaults), or that it is erts's own choice. Override any of them in a study's base or with --set (e.g. --set agent.lr=3e-4).
base:
  agent:
    type: dqn
    lr: 1e-3              # Adam step size: torch.optim.Adam's default (CleanRL dqn.py 2.5e-4, SB3 1e-4)
    gamma: 0.99           # discount: CleanRL dqn.py and SB3 DQN default
    batch: 64             # minibatch: SB3 rl-zoo's CartPole-v1 DQN (CleanRL 128, SB3 default 32)
    target_update: 500    # hard target copy every 500 env steps: CleanRL dqn.py target_network_frequency
    tau_polyak: 0         # 0 = hard copy (CleanRL dqn.py tau 1.0); > 0 = Polyak rate as SB3's tau
    learning_starts: 500  # uniform random actions for the first 500 steps: erts's choice (CleanRL
                          # 10000, SB3 100); the paper's anneal final taus (0.195, 0.293) fit 500
    train_freq: 1         # one update per env step: erts's choice (CleanRL 10, SB3 4)
    huber_delta: 1.0      # Huber (smooth L1) loss, delta 1: SB3 DQN (F.smooth_l1_loss; CleanRL uses MSE)
    max_grad_norm: 10     # global gradient-norm clip: SB3 DQN max_grad_norm (CleanRL does not clip)
  torso:
    type: mlp
    width: 64             # two hidden layers of 64: SB3's default net_arch [64, 64]
    depth: 2              #   (CleanRL dqn.py uses 120-84)
    activation: relu      # ReLU: SB3 DQN and CleanRL dqn.py
  replay:
    type: uniform
    capacity: 10000       # replay capacity: CleanRL dqn.py buffer_size (SB3 1e6)
