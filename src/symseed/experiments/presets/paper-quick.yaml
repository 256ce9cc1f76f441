# paper-quick: every (env, algo) pair of symseed.agents.PAPER_PAIRS at 0%, two mixtures and
# 100%, 5 runs each, sized for about 40 minutes of wall time on 2 cores (PROVISIONAL budgets,
# tuned once every learner is measured).
name: paper-quick
description: >-
  Every environment x algorithm pair the paper uses, at 0% (uniform starts), 20% and 50%
  mixtures and 100% SymSeed, 5 runs each, with budgets small enough for about 40 minutes on
  2 cores.
runs: 5
seed: 0
p_seeds: [0.0, 0.2, 0.5, 1.0]
defaults:
  eval_episodes: 10
grid:
  - envs: [symseed/SafariCar-v0]
    algos: [q-learning, cat-rl]
    episodes: 3000
    eval_every: 300
    eval_unit: episodes
  - envs: [symseed/OfficeWorld1-v0, symseed/OfficeWorld2-v0, symseed/OfficeWorld3-v0]
    algos: [q-learning, cat-rl]
    episodes: 3000
    eval_every: 300
    eval_unit: episodes
  - envs: [symseed/BrakingCar-v0, CartPole-v1]
    algos: [q-learning, cat-rl]
    episodes: 2000
    eval_every: 200
    eval_unit: episodes
  - envs: [symseed/SafariCar-v0, symseed/BrakingCar-v0, CartPole-v1]
    algos: [dqn, ppo, a2c]
    budget_steps: 10000
    eval_every: 2500
    eval_unit: steps
  - envs: [symseed/BrakingCarContinuous-v0, Pendulum-v1, MountainCarContinuous-v0]
    algos: [ppo, a2c]
    budget_steps: 10000
    eval_every: 2500
    eval_unit: steps
  - envs: [symseed/BrakingCarContinuous-v0, Pendulum-v1, MountainCarContinuous-v0]
    algos: [sac, td3]
    budget_steps: 1500
    eval_every: 500
    eval_unit: steps
