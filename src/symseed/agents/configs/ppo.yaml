# Stable-Baselines3 PPO (symseed/agents/sb3.py). Schema 1. Sources as in dqn.yaml: "zoo" =
# rl-baselines3-zoo hyperparams/ppo.yml (commit 22e3ff2) for that id; "sb3" = SB3's default.
# rl-zoo3's `normalize` (VecNormalize) is not used: every algorithm sees the raw observation.
schema: 1
defaults:
  policy: MlpPolicy     # sb3
  n_envs: 1             # sb3
  n_timesteps: 100000   # ours
  eval_every: 10000     # ours
  eval_unit: steps

CartPole-v1:            # all zoo
  n_envs: 8
  n_timesteps: 100000
  n_steps: 32
  batch_size: 256
  gae_lambda: 0.8
  gamma: 0.98
  n_epochs: 20
  ent_coef: 0.0
  learning_rate: lin_0.001
  clip_range: lin_0.2

symseed/SafariCar-v0:   # zoo MountainCar-v0 (without normalize)
  n_envs: 16
  n_timesteps: 1000000
  n_steps: 16
  gae_lambda: 0.98
  gamma: 0.99
  n_epochs: 4
  ent_coef: 0.0

symseed/BrakingCar-v0: {n_timesteps: 100000}                # ours; sb3 defaults otherwise
symseed/BrakingCarContinuous-v0: {n_timesteps: 100000}      # ours; sb3 defaults otherwise

Pendulum-v1:            # all zoo
  n_envs: 4
  n_timesteps: 100000
  n_steps: 1024
  gae_lambda: 0.95
  gamma: 0.9
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 1.0e-3
  clip_range: 0.2
  use_sde: true
  sde_sample_freq: 4

MountainCarContinuous-v0:  # all zoo (without normalize)
  n_envs: 1
  n_timesteps: 20000
  batch_size: 256
  n_steps: 8
  gamma: 0.9999
  learning_rate: 7.77e-05
  ent_coef: 0.00429
  clip_range: 0.1
  n_epochs: 10
  gae_lambda: 0.9
  max_grad_norm: 5
  vf_coef: 0.19
  use_sde: true
  policy_kwargs: {log_std_init: -3.29, ortho_init: false}
