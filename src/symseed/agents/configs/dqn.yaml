# Stable-Baselines3 DQN (symseed/agents/sb3.py). Schema 1. rl-zoo3 style: one section per env id.
# Source of values: "zoo" = rl-baselines3-zoo hyperparams/dqn.yml (commit 22e3ff2, 2026-04-23)
# for that env id; "zoo MountainCar-v0" = borrowed from that id (Safari Car is a two-hill
# Mountain Car); "sb3" = Stable-Baselines3's own default; "ours" = our choice.
# rl-zoo3's `normalize` (VecNormalize) is not used: every algorithm sees the raw observation.
# policy_kwargs.net_arch as a list; schedules as "lin_<initial value>" (linear to 0).
schema: 1
defaults:
  policy: MlpPolicy     # sb3
  n_envs: 1             # sb3
  n_timesteps: 100000   # ours
  eval_every: 10000     # ours: every 10k environment steps
  eval_unit: steps

CartPole-v1:            # all zoo
  n_timesteps: 50000
  learning_rate: 2.3e-3
  batch_size: 64
  buffer_size: 100000
  learning_starts: 1000
  gamma: 0.99
  target_update_interval: 10
  train_freq: 256
  gradient_steps: 128
  exploration_fraction: 0.16
  exploration_final_eps: 0.04
  policy_kwargs: {net_arch: [256, 256]}

MountainCar-v0:         # all zoo
  n_timesteps: 120000
  learning_rate: 4.0e-3
  batch_size: 128
  buffer_size: 10000
  learning_starts: 1000
  gamma: 0.98
  target_update_interval: 600
  train_freq: 16
  gradient_steps: 8
  exploration_fraction: 0.2
  exploration_final_eps: 0.07
  policy_kwargs: {net_arch: [256, 256]}

symseed/SafariCar-v0:   # all zoo MountainCar-v0
  n_timesteps: 120000
  learning_rate: 4.0e-3
  batch_size: 128
  buffer_size: 10000
  learning_starts: 1000
  gamma: 0.98
  target_update_interval: 600
  train_freq: 16
  gradient_steps: 8
  exploration_fraction: 0.2
  exploration_final_eps: 0.07
  policy_kwargs: {net_arch: [256, 256]}

symseed/BrakingCar-v0:  # sb3 defaults except:
  n_timesteps: 50000    # ours
  learning_starts: 1000 # ours (sb3: 100)
  exploration_fraction: 0.2  # ours

symseed/OfficeWorld1-v0: {n_timesteps: 500000}   # ours; sb3 defaults otherwise
symseed/OfficeWorld2-v0: {n_timesteps: 500000}
symseed/OfficeWorld3-v0: {n_timesteps: 500000}
