# Stable-Baselines3 TD3 (symseed/agents/sb3.py). Schema 1. Sources as in dqn.yaml: "zoo" =
# rl-baselines3-zoo hyperparams/td3.yml (commit 22e3ff2); "sb3" = SB3's default.
# noise_type (normal | ornstein-uhlenbeck) and noise_std make the action noise, as in rl-zoo3.
schema: 1
defaults:
  policy: MlpPolicy     # sb3
  n_timesteps: 20000    # ours
  eval_every: 2000      # ours
  eval_unit: steps

Pendulum-v1:            # all zoo
  n_timesteps: 20000
  gamma: 0.98
  buffer_size: 200000
  learning_starts: 10000
  noise_type: normal
  noise_std: 0.1
  gradient_steps: 1
  train_freq: 1
  learning_rate: 1.0e-3
  policy_kwargs: {net_arch: [400, 300]}

MountainCarContinuous-v0:  # all zoo
  n_timesteps: 300000
  noise_type: ornstein-uhlenbeck
  noise_std: 0.5
  gradient_steps: 1
  train_freq: 1
  learning_rate: 1.0e-3
  batch_size: 256
  policy_kwargs: {net_arch: [400, 300]}

symseed/BrakingCarContinuous-v0:  # zoo Pendulum-v1, except learning_starts (ours: 1000)
  n_timesteps: 20000
  gamma: 0.98
  learning_starts: 1000
  noise_type: normal
  noise_std: 0.1
  learning_rate: 1.0e-3
  policy_kwargs: {net_arch: [400, 300]}
