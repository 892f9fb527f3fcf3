# GRPO defaults for the paper's Table 3 (include: [defaults/grpo.yaml]).
#
# The paper gives none of these values: it says only that every strategy shares "network,
# learning rate, and clipping". Each comment below names the standard implementation a value
# follows, or says that it is erts's own choice. Override any of them in a study's base or with --set.
base:
  agent:
    type: grpo
    group_size: 20        # G: the paper's Sec. 5 ("group size 20")
    shared_start: true    # every episode of a group resets with the same seed: GRPO's shared prompt
    lr: 3e-4              # Adam step size: CleanRL ppo.py learning_rate 2.5e-4 rounded to SB3's PPO 3e-4
    clip: 0.2             # surrogate clip epsilon: Schulman et al. 2017, CleanRL and SB3 default
    epochs: 4             # K update epochs per group: CleanRL ppo.py update_epochs
    minibatch: 512        # steps per minibatch: erts's choice (CleanRL: 128 steps x 4 envs / 4)
    max_grad_norm: 0.5    # global gradient-norm clip: CleanRL ppo.py and SB3 PPO default
    beta: 0               # no KL penalty to a reference policy: erts's choice (DeepSeekMath uses 0.04)
  torso:
    type: mlp
    width: 64             # two hidden layers of 64, tanh: CleanRL ppo.py's actor
    depth: 2
    activation: tanh
