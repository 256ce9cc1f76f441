# Stable-Baselines3 A2C (symseed/agents/sb3.py): the paper's "A3C" is asynchronous; SB3 has
# only its synchronous variant A2C, which is what runs here. Schema 1. Sources as in dqn.yaml:
# "zoo" = rl-baselines3-zoo hyperparams/a2c.yml (commit 22e3ff2); "sb3" = SB3's default.
# rl-zoo3's `normalize` (VecNormalize) is not used: every algorithm sees the raw observation.
schema: 1
defaults:
  policy: MlpPolicy     # sb3
  n_envs: 1             # sb3
  n_timesteps: 100000   # ours
  eval_every: 10000     # ours
  eval_unit: steps

CartPole-v1:            # zoo
  n_envs: 8
  n_timesteps: 500000
  ent_coef: 0.0

symseed/SafariCar-v0:   # zoo MountainCar-v0 (without normalize)
  n_envs: 16
  n_timesteps: 1000000
  ent_coef: 0.0

symseed/BrakingCar-v0: {n_timesteps: 100000}            # ours; sb3 defaults otherwise
symseed/BrakingCarContinuous-v0: {n_timesteps: 100000}  # ours; sb3 defaults otherwise

Pendulum-v1:            # all zoo (without normalize)
  n_envs: 8
  n_timesteps: 1000000
  ent_coef: 0.0
  max_grad_norm: 0.5
  n_steps: 8
  gae_lambda: 0.9
  vf_coef: 0.4
  gamma: 0.9
  use_rms_prop: true
  normalize_advantage: false
  learning_rate: lin_7e-4
  use_sde: true
  policy_kwargs: {log_std_init: -2, ortho_init: false}

MountainCarContinuous-v0:  # all zoo (without normalize)
  n_envs: 4
  n_steps: 100
  n_timesteps: 100000
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 16
  policy_kwargs: {log_std_init: 0.0, ortho_init: false}
