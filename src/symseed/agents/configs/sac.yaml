# Stable-Baselines3 SAC (symseed/agents/sb3.py). Schema 1. Sources as in dqn.yaml: "zoo" =
# rl-baselines3-zoo hyperparams/sac.yml (commit 22e3ff2); "sb3" = SB3's default.
schema: 1
defaults:
  policy: MlpPolicy     # sb3
  n_timesteps: 20000    # ours
  eval_every: 2000      # ours
  eval_unit: steps

Pendulum-v1:            # zoo
  n_timesteps: 20000
  learning_rate: 1.0e-3

MountainCarContinuous-v0:  # all zoo
  n_timesteps: 50000
  learning_rate: 3.0e-4
  buffer_size: 50000
  batch_size: 512
  ent_coef: 0.1
  train_freq: 32
  gradient_steps: 32
  gamma: 0.9999
  tau: 0.01
  learning_starts: 0
  use_sde: true
  policy_kwargs: {log_std_init: -3.67, net_arch: [64, 64]}

symseed/BrakingCarContinuous-v0:  # zoo Pendulum-v1 (a short-horizon continuous task)
  n_timesteps: 20000
  learning_rate: 1.0e-3
