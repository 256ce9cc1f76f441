# The paper's protocol (Sect. VI): every (env, algo) pair of symseed.agents.PAPER_PAIRS, all 11
# mixing ratios, 10 runs. Budgets: the paper's where it gives them (100K episodes of CAT-RL on
# Safari Car, Table I / Fig. 7; 5K episodes on the Office Worlds, Fig. 9-10), evaluation every
# 100 episodes from the same 10 states (Fig. 6, 9). Where the paper gives no budget, the
# package defaults of symseed/agents/configs/<algo>.yaml (rl-baselines3-zoo's n_timesteps where
# it has the environment). Meant for a cluster: symseed experiment --preset paper-full
# --backend ray (its expected cost is printed before it starts; --dry-run prints only that).
name: paper-full
description: >-
  The paper's protocol: every environment x algorithm pair the paper uses, mixing ratios 0% to
  100% in steps of 10%, 10 runs each; 100K episodes for the tabular learners on Safari Car, 5K on
  the Office Worlds, the package defaults (rl-baselines3-zoo budgets) elsewhere.
runs: 10
seed: 0
p_seeds: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
defaults:
  eval_episodes: 10
grid:
  - envs: [symseed/SafariCar-v0]
    algos: [q-learning, cat-rl]
    episodes: 100000          # the paper: 100K episodes (Table I, Fig. 7)
    eval_every: 100
    eval_unit: episodes
  - envs: [symseed/OfficeWorld1-v0, symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
    algos: [q-learning, cat-rl]
    episodes: 5000            # the paper: 5K episodes (Fig. 9, 10)
    eval_every: 100
    eval_unit: episodes
  - envs: [symseed/BrakingCar-v0, CartPole-v1]
    algos: [q-learning, cat-rl]     # package defaults (5000 episodes)
  - envs: [symseed/SafariCar-v0, symseed/BrakingCar-v0, CartPole-v1]
    algos: [dqn, ppo, a2c]          # package defaults (rl-baselines3-zoo budgets)
  - envs: [symseed/BrakingCarContinuous-v0, Pendulum-v1, MountainCarContinuous-v0]
    algos: [ppo, a2c, sac, td3]     # package defaults (rl-baselines3-zoo budgets)
